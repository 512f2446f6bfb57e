# The build's structure: core/'s folders include only what the DAG in
# core/CMakeLists.txt lets them, and kplan-server holds nothing of the
# offline CTM builder (core/ctm).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
get_property(dag GLOBAL PROPERTY KPLAN_CORE_DAG_ARGS)
set(check ${CMAKE_CURRENT_SOURCE_DIR}/check_core_includes.py)
add_test(NAME core_includes_follow_dag
  COMMAND Python3::Interpreter ${check} --core ${PROJECT_SOURCE_DIR}/core ${dag})
add_test(NAME core_includes_check_self_test
  COMMAND Python3::Interpreter ${check} --self-test)

# core/ctm is namespace kplan::ctm; nothing else is.
set(ctm_symbols "kplan::ctm::")
if(TARGET kplan-server)
  add_test(NAME server_lacks_ctm_builder
    COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM}
      -DBINARY=$<TARGET_FILE:kplan-server> -DPATTERN=${ctm_symbols}
      -DEXPECT=absent -P ${CMAKE_CURRENT_SOURCE_DIR}/check_symbols.cmake)
endif()
# The same pattern finds the builder where it is linked: the check can fail.
if(TARGET kplan-ctm)
  add_test(NAME ctm_tool_holds_ctm_builder
    COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM}
      -DBINARY=$<TARGET_FILE:kplan-ctm> -DPATTERN=${ctm_symbols}
      -DEXPECT=present -P ${CMAKE_CURRENT_SOURCE_DIR}/check_symbols.cmake)
endif()
set_tests_properties(core_includes_follow_dag core_includes_check_self_test
  PROPERTIES LABELS structure)
