kplan_add_test(util_test SOURCES
  available_memory_test.cc
  parallel_for_test.cc
  quote_test.cc
  read_file_test.cc)
