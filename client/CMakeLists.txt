# kplan: the command-line client.
add_executable(kplan
  main.cc
  channel.cc
  complexity_command.cc
  health_command.cc
  loadtest_command.cc
  loadtest_report.cc
  planning_commands.cc
  render.cc
  request_flags.cc
  rss_probe.cc
  tables_command.cc)
target_link_libraries(kplan PRIVATE kplan_core kplan_proto absl::status absl::statusor
  absl::flags absl::flags_parse absl::flags_usage
  absl::strings absl::time)
