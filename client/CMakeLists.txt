# Reading a running server from outside (metrics endpoint, RSS): shared by
# the CLI's load tool and the server tests.
add_library(kplan_server_scrape STATIC metrics_scrape.cc rss_probe.cc)
target_include_directories(kplan_server_scrape PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(kplan_server_scrape PUBLIC absl::status absl::statusor
  absl::strings)

# CLI11 (Debian's libcli11-dev, header-only): subcommands, flags and help.
find_package(CLI11 CONFIG REQUIRED)

# The CLI's parts without a channel: the command line (on CLI11), output
# (text, protobuf JSON lines, errors), renderings and the load report;
# unit-tested by tests/client.
add_library(kplan_cli STATIC
  command_line.cc
  loadtest_report.cc
  output.cc
  render.cc)
target_include_directories(kplan_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(kplan_cli PUBLIC kplan_proto kplan_maps kplan_util
  absl::status absl::statusor absl::strings absl::time PRIVATE CLI11::CLI11)

# kplan: the command-line client.
add_executable(kplan
  main.cc
  channel.cc
  complexity_command.cc
  health_command.cc
  info_command.cc
  loadtest_command.cc
  planning_commands.cc
  request_flags.cc
  scenarios.cc
  tables_command.cc)
target_link_libraries(kplan PRIVATE kplan_cli kplan_server_scrape kplan_maps
  kplan_util kplan_proto absl::status absl::statusor absl::strings absl::time)
target_compile_definitions(kplan PRIVATE KPLAN_VERSION="${PROJECT_VERSION}")
