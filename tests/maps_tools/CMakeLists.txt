kplan_add_test(maps_tools_test
  SOURCES map_generators_test.cc
  LIBS kplan_map_generators)
