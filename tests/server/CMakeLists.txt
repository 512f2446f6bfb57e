add_library(kplan_server_test_support STATIC ../support/server_process.cc)
target_link_libraries(kplan_server_test_support PUBLIC kplan_test_support
  absl::status absl::statusor absl::strings absl::time)

kplan_add_test(server_test SOURCES
  bounded_request_test.cc
  estimate_complexity_test.cc
  invalid_spec_test.cc
  maps_rpc_test.cc
  planning_rpc_test.cc
  scale_out_test.cc
  server_lifecycle_test.cc
  LIBS kplan_server_test_support kplan_server_scrape kplan_proto)
target_compile_definitions(server_test PRIVATE
  KPLAN_SERVER_BINARY="$<TARGET_FILE:kplan-server>")
add_dependencies(server_test kplan-server)

kplan_add_test(cli_test SOURCES cli_test.cc
  LIBS kplan_server_test_support kplan_proto)
target_compile_definitions(cli_test PRIVATE
  KPLAN_SERVER_BINARY="$<TARGET_FILE:kplan-server>"
  KPLAN_CLI_BINARY="$<TARGET_FILE:kplan>"
  KPLAN_VERSION="${PROJECT_VERSION}"
  KPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(cli_test kplan-server kplan)

# Every subcommand's --format jsonl output parsed back into its message.
kplan_add_test(cli_jsonl_test SOURCES cli_jsonl_test.cc
  LIBS kplan_server_test_support kplan_proto)
target_compile_definitions(cli_jsonl_test PRIVATE
  KPLAN_SERVER_BINARY="$<TARGET_FILE:kplan-server>"
  KPLAN_CLI_BINARY="$<TARGET_FILE:kplan>")
add_dependencies(cli_jsonl_test kplan-server kplan)

kplan_add_test(fault_test SOURCES fault_test.cc
  LIBS kplan_server_test_support kplan_server_scrape kplan_proto)
target_compile_definitions(fault_test PRIVATE
  KPLAN_SERVER_BINARY="$<TARGET_FILE:kplan-server>")
add_dependencies(fault_test kplan-server)

# Makes its certificates with the openssl command (skipped without it).
kplan_add_test(tls_test SOURCES tls_test.cc
  LIBS kplan_server_test_support kplan_proto)
target_compile_definitions(tls_test PRIVATE
  KPLAN_SERVER_BINARY="$<TARGET_FILE:kplan-server>"
  KPLAN_CLI_BINARY="$<TARGET_FILE:kplan>")
add_dependencies(tls_test kplan-server kplan)

# kplan cops --map / --scen end to end.
kplan_add_test(cli_maps_test SOURCES cli_maps_test.cc
  LIBS kplan_server_test_support kplan_proto)
target_compile_definitions(cli_maps_test PRIVATE
  KPLAN_SERVER_BINARY="$<TARGET_FILE:kplan-server>"
  KPLAN_CLI_BINARY="$<TARGET_FILE:kplan>")
add_dependencies(cli_maps_test kplan-server kplan)
