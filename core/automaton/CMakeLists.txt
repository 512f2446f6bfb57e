target_sources(kplan_core PRIVATE automaton.cc grid_world.cc)
