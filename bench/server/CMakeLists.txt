kplan_add_bench(server_bench SOURCES server_bench.cc LIBS kplan_service)
target_include_directories(server_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
if(TARGET kplan_server_test_support)
  # Starts real kplan-server processes: the cold first call of a fresh one.
  kplan_add_bench(fresh_server_bench SOURCES fresh_server_bench.cc
    LIBS kplan_server_test_support kplan_proto GTest::gtest)
  target_include_directories(fresh_server_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(fresh_server_bench PRIVATE
    KPLAN_SERVER_BINARY="$<TARGET_FILE:kplan-server>")
  add_dependencies(fresh_server_bench kplan-server)
endif()
