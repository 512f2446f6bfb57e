find_package(Threads REQUIRED)
target_sources(kplan_util PRIVATE quote.cc)
target_link_libraries(kplan_util PUBLIC absl::status absl::statusor
  absl::strings Threads::Threads)
