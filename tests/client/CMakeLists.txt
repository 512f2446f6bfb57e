kplan_add_test(metrics_scrape_test SOURCES metrics_scrape_test.cc
  LIBS kplan_server_scrape)
kplan_add_test(cli_output_test SOURCES cli_output_test.cc
  LIBS kplan_cli kplan_proto)
