kplan_add_test(memory_test
  SOURCES
    chunked_array_test.cc
    recycled_array_test.cc)
