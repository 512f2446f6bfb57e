# kplan_map_generators: deterministic maze, rooms, random and open maps
# (GridMap, core/maps/movingai.h) and start/goal problems on them, for the
# benchmarks, tests and kplan-mapgen.
add_library(kplan_map_generators STATIC map_generators.cc)
target_link_libraries(kplan_map_generators PUBLIC kplan_maps kplan_automaton)

# kplan-mapgen: writes a generated map as .map and, optionally, a .scen.
add_executable(kplan-mapgen mapgen_main.cc)
target_link_libraries(kplan-mapgen PRIVATE kplan_map_generators
  absl::flags absl::flags_parse absl::flags_usage)
install(TARGETS kplan-mapgen
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT tools)
