# Reading a running server from outside (metrics endpoint, RSS): shared by
# the CLI's load tool and the server tests.
add_library(kplan_server_scrape STATIC metrics_scrape.cc rss_probe.cc)
target_include_directories(kplan_server_scrape PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(kplan_server_scrape PUBLIC absl::status absl::statusor
  absl::strings)

# kplan: the command-line client.
add_executable(kplan
  main.cc
  channel.cc
  command_line.cc
  complexity_command.cc
  health_command.cc
  loadtest_command.cc
  loadtest_report.cc
  output.cc
  planning_commands.cc
  render.cc
  request_flags.cc
  tables_command.cc)
target_link_libraries(kplan PRIVATE kplan_server_scrape kplan_core kplan_proto absl::status absl::statusor
  absl::flags absl::flags_parse absl::flags_usage
  absl::strings absl::time)
