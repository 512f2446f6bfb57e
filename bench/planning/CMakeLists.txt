kplan_add_bench(planning_bench SOURCES planning_bench.cc)
