# tubescope_database: results/tubescope.db: the connection, migrations and Statement, and the
# stores of the lowest layer: runs and frames, events, the loading history, the record
# summary `info` prints.
tubescope_library(database
  SOURCES
    database.cc
    database_schema.cc
    event_store.cc
    gauge_log_store.cc
    load_history_store.cc
    record_summary.cc
    run_store.cc
  PUBLIC_DEPS
    tubescope::record tubescope::util
  PRIVATE_DEPS
    SQLite::SQLite3)
