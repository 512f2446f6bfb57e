kplan_add_test(util_test SOURCES
  parallel_for_test.cc
  quote_test.cc
  read_file_test.cc)
