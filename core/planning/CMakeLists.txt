target_sources(kplan_core PRIVATE
  brute_force.cc
  dynamic_programming.cc
  plan_search.cc
  search_types.cc)
