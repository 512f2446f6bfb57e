kplan_add_test(maps_test SOURCES movingai_test.cc grid_paths_test.cc
  LIBS kplan_test_support)
