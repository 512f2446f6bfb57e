kplan_add_bench(planning_bench SOURCES planning_bench.cc)
if(TARGET kplan_map_generators)
  kplan_add_bench(map_bench SOURCES map_bench.cc LIBS kplan_map_generators)
endif()
