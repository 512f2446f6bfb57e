# kplan_core: the plain C++ library (complexity, ctm, automaton, planning).
# It must never depend on gRPC or protobuf; errors are absl::Status.
add_library(kplan_core STATIC)
target_include_directories(kplan_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(kplan_core PUBLIC
  absl::status absl::statusor absl::strings absl::str_format absl::span
  absl::flat_hash_map absl::inlined_vector absl::synchronization absl::time
  absl::random_random)

# One folder per concept; each adds its sources with target_sources().
# memory/ (chunked storage shared by complexity and planning) and util/
# (helpers every module uses) are always built.
add_subdirectory(memory)
add_subdirectory(util)
# budget/ (the limits every long loop polls) likewise.
add_subdirectory(budget)
foreach(module ${KPLAN_MODULES})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
