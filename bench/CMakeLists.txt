# kplan_add_bench(NAME SOURCES... [LIBS ...]): one Google Benchmark binary in build/bench.
function(kplan_add_bench name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} kplan_core benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE
    KPLAN_SOURCE_DIR="${KPLAN_SOURCE_DIR}" KPLAN_SHARED_DIR="${KPLAN_SHARED_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
endfunction()

foreach(module ${KPLAN_MODULES_BUILT})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
if(KPLAN_BUILD_SERVICE AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/server/CMakeLists.txt)
  add_subdirectory(server)
endif()
