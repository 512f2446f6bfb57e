target_sources(kplan_core PRIVATE
  bfs_path.cc
  build_cost.cc
  estimator_request.cc
  grid_request.cc
  scap_request.cc
  start_states.cc)
