target_sources(kplan_planning PRIVATE
  admissible_set.cc
  brute_force.cc
  completion_bound.cc
  dynamic_programming.cc
  objective_bounds.cc
  plan_search.cc
  scap.cc
  search_types.cc
  stage_classes.cc)
target_link_libraries(kplan_planning PUBLIC absl::status absl::statusor
  absl::str_format absl::time absl::span)
