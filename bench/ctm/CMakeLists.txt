kplan_add_bench(ctm_bench SOURCES ctm_bench.cc)
