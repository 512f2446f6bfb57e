# core/: the plain C++ library, one static library kplan_<folder> per folder.
# It never depends on gRPC or protobuf; errors are absl::Status.
#
# The folder DAG, written once: "folder: the core folders it depends on".
# A folder's target links exactly these (PUBLIC), and it may include only
# their headers and its own (tests/structure/check_core_includes.py, run by
# ctest, fails otherwise, and on a cycle or a folder missing here). A folder
# comes after the folders it depends on. Adding a folder is one line here
# plus its own CMakeLists.txt, which adds its sources and the absl parts it
# uses: target_sources(kplan_<folder> PRIVATE ...),
# target_link_libraries(kplan_<folder> PUBLIC absl::...).
set(KPLAN_CORE_DAG
  "util:"
  "memory:"
  "budget:"
  "cache: budget"
  "complexity: memory util"
  "automaton: util"
  "maps: automaton util"
  "ctm: complexity util"
  "planning: automaton budget complexity memory"
  "requests: automaton budget complexity maps planning util"
)
# Always built, with their tests: the folders everything else stands on.
set(KPLAN_CORE_BASE util memory budget)

set(folders "")
set(dag_args "")
foreach(line IN LISTS KPLAN_CORE_DAG)
  string(REGEX MATCH "^([a-z_]+):(.*)$" matched "${line}")
  if(NOT matched)
    message(FATAL_ERROR "core/CMakeLists.txt: bad KPLAN_CORE_DAG line \"${line}\"")
  endif()
  set(folder ${CMAKE_MATCH_1})
  string(STRIP "${CMAKE_MATCH_2}" deps)
  separate_arguments(deps UNIX_COMMAND "${deps}")
  list(APPEND folders ${folder})
  list(JOIN deps "," joined)
  list(APPEND dag_args "${folder}:${joined}")
  set(deps_of_${folder} ${deps})
endforeach()

# KPLAN_MODULES "all": every folder; otherwise the listed modules and the
# base. Tests, benchmarks and tools are built for these (KPLAN_MODULES_BUILT,
# seen by the whole project). The libraries of the other folders are declared
# but left out of `all`: built only when something links them (the server
# links planning, maps, ... but never ctm).
if(KPLAN_MODULES STREQUAL "all")
  set(built ${folders})
else()
  set(built ${KPLAN_CORE_BASE} ${KPLAN_MODULES})
  foreach(module IN LISTS KPLAN_MODULES)
    if(NOT module IN_LIST folders)
      message(FATAL_ERROR "KPLAN_MODULES names \"${module}\", which is not a "
              "folder of core/ (KPLAN_CORE_DAG in core/CMakeLists.txt)")
    endif()
  endforeach()
endif()
set(KPLAN_MODULES_BUILT ${built} PARENT_SCOPE)
set_property(GLOBAL PROPERTY KPLAN_CORE_DAG_ARGS ${dag_args})

foreach(folder IN LISTS folders)
  set(target kplan_${folder})
  add_library(${target} STATIC)
  target_include_directories(${target} PUBLIC ${PROJECT_SOURCE_DIR})
  foreach(dep IN LISTS deps_of_${folder})
    if(NOT TARGET kplan_${dep})
      message(FATAL_ERROR "core/${folder} depends on core/${dep}, which is "
              "not declared before it in KPLAN_CORE_DAG")
    endif()
    target_link_libraries(${target} PUBLIC kplan_${dep})
  endforeach()
  if(NOT folder IN_LIST built)
    set_target_properties(${target} PROPERTIES EXCLUDE_FROM_ALL TRUE)
  endif()
  add_subdirectory(${folder})
endforeach()

# kplan_core: every built folder, for the tests, benchmarks and tools that
# want all of them.
add_library(kplan_core INTERFACE)
foreach(folder IN LISTS built)
  target_link_libraries(kplan_core INTERFACE kplan_${folder})
endforeach()
