# Fuzz targets: each <name>_fuzzer.cc defines LLVMFuzzerTestOneInput.
#  * KPLAN_FUZZ=ON (clang): fuzz_<name> links libFuzzer; tools/fuzz.sh runs
#    it on a copy of corpus/<name>/.
#  * Otherwise (GCC, every ordinary and sanitizer build): fuzz_<name> links
#    replay_main.cc instead, and ctest runs it once over corpus/<name>/, so
#    the seeds, regression inputs of fixed crashes among them, are checked by
#    the normal test suite.
# `rpc` drives the gRPC service in process, so it needs the service
# (KPLAN_BUILD_SERVICE=ON); fuzz_<name>_LIBS lists what a target links
# besides kplan_core.
set(KPLAN_FUZZ_TARGETS automaton_spec complexity ctm_table grid_world movingai)
if(TARGET kplan_service)
  list(APPEND KPLAN_FUZZ_TARGETS rpc)
  set(fuzz_rpc_LIBS kplan_service kplan_proto)
endif()

foreach(name ${KPLAN_FUZZ_TARGETS})
  set(target fuzz_${name})
  if(KPLAN_FUZZ)
    add_executable(${target} ${name}_fuzzer.cc)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(${target} ${name}_fuzzer.cc replay_main.cc)
    add_test(NAME ${target}_corpus
      COMMAND ${target} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
    set_tests_properties(${target}_corpus PROPERTIES TIMEOUT 120 LABELS fuzz)
  endif()
  target_link_libraries(${target} PRIVATE kplan_core ${fuzz_${name}_LIBS})
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${target} PRIVATE
    KPLAN_SHARED_DIR="${KPLAN_SHARED_DIR}")
  set_target_properties(${target} PROPERTIES
    RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
endforeach()

if(COMMAND kplan_sanitizer_env)
  kplan_sanitizer_env()
endif()
