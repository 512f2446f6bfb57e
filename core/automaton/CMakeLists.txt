target_sources(kplan_automaton PRIVATE automaton.cc grid_world.cc)
target_link_libraries(kplan_automaton PUBLIC absl::flat_hash_set absl::status
  absl::statusor absl::str_format absl::strings)
