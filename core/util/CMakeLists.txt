target_sources(kplan_core PRIVATE quote.cc)
