# The foundation, three targets: utilities (util/), the record model (record/) and the
# database with the stores of the lowest layer (database/).
add_subdirectory(util)
add_subdirectory(record)
add_subdirectory(database)
