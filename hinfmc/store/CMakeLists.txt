# store/: the results database — its schema, the block writer's inserts, the reader every
# command reads through, the integrity checksums, shard merging, the campaign summary and the directory lock.
add_library(hinfmc_store STATIC
  campaign_store.cpp
  integrity.cpp
  result_database.cpp
  result_reader.cpp
  result_store.cpp
  shard_merge.cpp
  summarize.cpp
)
hinfmc_library(hinfmc_store store)
target_link_libraries(hinfmc_store PUBLIC hinfmc_engine hinfmc_statistics SQLite::SQLite3
  PRIVATE Boost::headers)
