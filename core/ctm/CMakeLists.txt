# Turing machine simulation and CTM table building.
target_sources(kplan_core PRIVATE
  counts_to_table.cc
  ctm_builder.cc
  machine.cc
  merge_counts.cc
  output_counts.cc
  sampler.cc
  simulator.cc
  table_compare.cc
  tree_enumerator.cc)
