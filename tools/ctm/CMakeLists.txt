# kplan-ctm: builds, compares, inspects and converts CTM tables.
add_executable(kplan-ctm main.cc build_command.cc merge_commands.cc
  table_commands.cc)
target_link_libraries(kplan-ctm PRIVATE kplan_ctm kplan_complexity kplan_util
  absl::flags absl::flags_parse absl::flags_usage)

# Rebuilds data/ctm/ (about an hour per sampled table on 2 cores).
add_custom_target(ctm_tables
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/regenerate_tables.sh
          $<TARGET_FILE:kplan-ctm> ${PROJECT_SOURCE_DIR}/data/ctm
  DEPENDS kplan-ctm
  USES_TERMINAL
  COMMENT "Regenerating the CTM tables in data/ctm")
