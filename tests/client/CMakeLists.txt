kplan_add_test(metrics_scrape_test SOURCES metrics_scrape_test.cc
  LIBS kplan_server_scrape)
