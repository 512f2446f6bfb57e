include(GoogleTest)

# kplan_add_test(NAME SOURCES... [LIBS ...]): one gtest binary, registered with ctest.
function(kplan_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} kplan_core GTest::gtest_main GTest::gmock)
  target_compile_definitions(${name} PRIVATE
    KPLAN_SOURCE_DIR="${KPLAN_SOURCE_DIR}" KPLAN_SHARED_DIR="${KPLAN_SHARED_DIR}"
    KPLAN_BINARY_DIR="${CMAKE_BINARY_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

add_library(kplan_test_support INTERFACE)
target_include_directories(kplan_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})

foreach(module ${KPLAN_MODULES})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
add_subdirectory(deploy)
if(KPLAN_BUILD_SERVICE)
  foreach(module server client)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
      add_subdirectory(${module})
    endif()
  endforeach()
  add_subdirectory(callers)
endif()
