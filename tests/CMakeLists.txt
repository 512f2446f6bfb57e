include(GoogleTest)

# Sanitizer builds (KPLAN_SANITIZE): the runtime options every test runs
# with; the server and CLI started by a test inherit them. A report exits
# with 66 (tests/support/server_process.cc fails the test when its server
# does) and LeakSanitizer runs at exit. Suppressions cover system libraries
# only: uninstrumented ones for TSan (sanitizers/tsan.supp), c-ares's
# in-flight DNS query at exit for LSan (sanitizers/lsan.supp).
set(KPLAN_SANITIZER_EXIT_CODE 66)
set(KPLAN_SANITIZER_ENV "")
if(KPLAN_SANITIZE)
  set(code ${KPLAN_SANITIZER_EXIT_CODE})
  set(KPLAN_SANITIZER_ENV
    "ASAN_OPTIONS=halt_on_error=1:exitcode=${code}:detect_leaks=1:strict_init_order=1:check_initialization_order=1"
    "LSAN_OPTIONS=exitcode=${code}:suppressions=${CMAKE_CURRENT_SOURCE_DIR}/sanitizers/lsan.supp"
    "UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1:exitcode=${code}"
    "TSAN_OPTIONS=halt_on_error=1:exitcode=${code}:second_deadlock_stack=1:suppressions=${CMAKE_CURRENT_SOURCE_DIR}/sanitizers/tsan.supp")
endif()

# kplan_add_test(NAME SOURCES... [LIBS ...]): one gtest binary, registered with ctest.
function(kplan_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} kplan_core GTest::gtest_main GTest::gmock)
  target_compile_definitions(${name} PRIVATE
    KPLAN_SOURCE_DIR="${KPLAN_SOURCE_DIR}" KPLAN_SHARED_DIR="${KPLAN_SHARED_DIR}"
    KPLAN_BINARY_DIR="${CMAKE_BINARY_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  if(KPLAN_SANITIZER_ENV)
    # gtest_discover_tests flattens a list-valued ENVIRONMENT property into
    # separate arguments, but it runs discovery and every test through the
    # target's CROSSCOMPILING_EMULATOR, so `cmake -E env` sets the options.
    set_target_properties(${name} PROPERTIES CROSSCOMPILING_EMULATOR
      "${CMAKE_COMMAND};-E;env;${KPLAN_SANITIZER_ENV}")
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

# Sets the sanitizer options on the plain add_test() tests of the calling
# directory (call it at the end of that directory's CMakeLists.txt).
function(kplan_sanitizer_env)
  if(KPLAN_SANITIZER_ENV)
    get_property(plain_tests DIRECTORY PROPERTY TESTS)
    foreach(t IN LISTS plain_tests)
      set_property(TEST ${t} APPEND PROPERTY ENVIRONMENT ${KPLAN_SANITIZER_ENV})
    endforeach()
  endif()
endfunction()

add_library(kplan_test_support INTERFACE)
target_include_directories(kplan_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})

foreach(module ${KPLAN_MODULES_BUILT})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
# tools/maps (built with the maps module).
if(TARGET kplan_map_generators)
  add_subdirectory(maps_tools)
endif()
add_subdirectory(deploy)
add_subdirectory(ctm_shards)
add_subdirectory(ctm_cli)
add_subdirectory(ctm_import)
add_subdirectory(reproduce)
add_subdirectory(fuzz)
add_subdirectory(structure)
if(KPLAN_BUILD_SERVICE)
  foreach(module server client)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
      add_subdirectory(${module})
    endif()
  endforeach()
  add_subdirectory(callers)
  add_subdirectory(install)
endif()
