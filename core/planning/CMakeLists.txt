target_sources(kplan_core PRIVATE
  admissible_set.cc
  brute_force.cc
  chunk_pool.cc
  completion_bound.cc
  dynamic_programming.cc
  node_arena.cc
  plan_search.cc
  scap.cc
  search_types.cc
  stage_classes.cc)
