target_sources(kplan_maps PRIVATE movingai.cc grid_paths.cc)
target_link_libraries(kplan_maps PUBLIC absl::status absl::statusor
  absl::str_format absl::strings)
