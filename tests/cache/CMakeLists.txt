kplan_add_test(cache_test SOURCES shared_cache_test.cc)
