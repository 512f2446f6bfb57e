target_sources(kplan_memory PRIVATE
  chunk_pool.cc)
