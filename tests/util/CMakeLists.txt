kplan_add_test(util_test SOURCES quote_test.cc)
