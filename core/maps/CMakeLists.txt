target_sources(kplan_core PRIVATE movingai.cc grid_paths.cc)
