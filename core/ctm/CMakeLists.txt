# Turing machine simulation and CTM table building (kplan-ctm, offline).
target_sources(kplan_ctm PRIVATE
  counts_to_table.cc
  ctm_builder.cc
  machine.cc
  merge_counts.cc
  output_counts.cc
  sampler.cc
  simulator.cc
  table_compare.cc
  tree_enumerator.cc)
target_link_libraries(kplan_ctm PUBLIC absl::core_headers absl::flat_hash_map
  absl::status absl::statusor absl::str_format absl::strings absl::time
  absl::span)
