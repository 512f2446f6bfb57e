target_sources(kplan_core PRIVATE
  bdm.cc
  ctm_table.cc
  ctm_table_io.cc
  ctm_table_set.cc
  incremental_bdm.cc
  lz76.cc
  normalized_index.cc
  symbols.cc)
