target_sources(kplan_core PRIVATE
  chunk_pool.cc)
