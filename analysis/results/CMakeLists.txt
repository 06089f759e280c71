# tubescope_results: processing's tables in results/tubescope.db (ResultStore) and the shard
# databases of cluster tasks with their merge (ShardStore).
tubescope_library(results
  SOURCES
    field_store.cc
    result_store.cc
    shard_store.cc
  PUBLIC_DEPS
    tubescope::database tubescope::record)
