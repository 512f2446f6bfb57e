kplan_add_bench(complexity_bench SOURCES complexity_bench.cc)
target_include_directories(complexity_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
