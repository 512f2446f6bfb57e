find_package(Threads REQUIRED)
target_sources(kplan_util PRIVATE available_memory.cc pem_file.cc quote.cc read_file.cc)
target_link_libraries(kplan_util PUBLIC absl::status absl::statusor
  absl::strings absl::time Threads::Threads)
