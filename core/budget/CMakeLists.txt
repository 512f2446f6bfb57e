target_sources(kplan_budget PRIVATE
  work_budget.cc)
target_link_libraries(kplan_budget PUBLIC absl::status absl::str_format
  absl::time)
