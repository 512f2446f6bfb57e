kplan_add_bench(server_bench SOURCES server_bench.cc LIBS kplan_service)
target_include_directories(server_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
