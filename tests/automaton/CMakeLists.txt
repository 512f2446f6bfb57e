kplan_add_test(automaton_test SOURCES automaton_test.cc grid_world_test.cc)
