target_sources(kplan_requests PRIVATE
  bfs_path.cc
  build_cost.cc
  estimator_request.cc
  grid_request.cc
  scap_request.cc
  search_request.cc
  start_states.cc)
target_link_libraries(kplan_requests PUBLIC absl::status absl::statusor
  absl::strings absl::str_format absl::time)
