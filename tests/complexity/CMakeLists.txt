kplan_add_test(complexity_test SOURCES
  normalized_index_test.cc
  ctm_table_test.cc
  bdm_test.cc
  incremental_bdm_test.cc
  lz76_test.cc
  pybdm_vectors_test.cc
  symbols_test.cc
  LIBS kplan_test_support)
