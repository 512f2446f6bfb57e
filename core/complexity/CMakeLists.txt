target_sources(kplan_complexity PRIVATE
  bdm.cc
  ctm_table.cc
  ctm_table_io.cc
  ctm_table_set.cc
  incremental_bdm.cc
  lz76.cc
  normalized_index.cc
  symbols.cc)
target_link_libraries(kplan_complexity PUBLIC absl::inlined_vector
  absl::status absl::statusor absl::str_format absl::strings absl::span)
