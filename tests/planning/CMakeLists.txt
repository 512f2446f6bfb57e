kplan_add_test(planning_test
  SOURCES
    budget_stop_test.cc
    chunk_pool_test.cc
    cops_vector_test.cc
    dynamic_programming_test.cc
    exact_search_test.cc
    node_arena_test.cc
    open_list_test.cc
    plan_search_test.cc
    scap_test.cc
  LIBS kplan_test_support)
