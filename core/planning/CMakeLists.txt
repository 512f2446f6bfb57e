target_sources(kplan_core PRIVATE
  admissible_set.cc
  brute_force.cc
  completion_bound.cc
  dynamic_programming.cc
  objective_bounds.cc
  plan_search.cc
  scap.cc
  search_types.cc
  stage_classes.cc)
