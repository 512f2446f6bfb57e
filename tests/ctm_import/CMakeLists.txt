# tools/ctm/import_pybdm.py: PyBDM's published CTM datasets -> kplan TSV
# tables. The test writes its own small pickles in PyBDM's structure and
# checks what kplan-ctm reads back from the converted tables.
if(TARGET kplan-ctm)
  find_package(Python3 COMPONENTS Interpreter REQUIRED)
  add_test(NAME ctm_import_pybdm
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_import_pybdm.py
            ${PROJECT_SOURCE_DIR}/tools/ctm/import_pybdm.py $<TARGET_FILE:kplan-ctm>)
  set_tests_properties(ctm_import_pybdm PROPERTIES TIMEOUT 600)
  kplan_sanitizer_env()
endif()
