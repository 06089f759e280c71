add_subdirectory(util)
add_subdirectory(record)
add_subdirectory(database)
