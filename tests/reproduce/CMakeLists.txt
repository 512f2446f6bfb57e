# tools/reproduce (collect, claims, render of docs/reproduction.md) on the
# recorded small-room CLI outputs in fixtures/; Python standard library only.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME reproduce_report_test
  COMMAND ${Python3_EXECUTABLE} -B -m unittest discover
          -s ${CMAKE_CURRENT_SOURCE_DIR} -p "test_*.py" -v)
set_tests_properties(reproduce_report_test PROPERTIES TIMEOUT 120)
