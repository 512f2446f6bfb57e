# kplan-ctm's command line for sampled builds, merges and checkpoints.
if(TARGET kplan-ctm)
  find_package(Python3 COMPONENTS Interpreter REQUIRED)
  add_test(NAME ctm_cli
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_ctm_cli.py
            $<TARGET_FILE:kplan-ctm> ${CMAKE_CURRENT_BINARY_DIR}/work)
  set_tests_properties(ctm_cli PROPERTIES TIMEOUT 600)
  kplan_sanitizer_env()
endif()
