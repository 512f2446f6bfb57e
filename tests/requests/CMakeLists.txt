kplan_add_test(requests_test
  SOURCES
    bfs_path_test.cc
    build_cost_test.cc
    estimator_request_test.cc
    grid_request_test.cc
    scap_request_test.cc
    search_request_test.cc
    start_states_test.cc
  LIBS kplan_test_support)
