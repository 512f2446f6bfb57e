cmake_minimum_required(VERSION 3.25)
project(kplan VERSION 0.1.0 LANGUAGES CXX)

# kplan: complexity-aware planning as a gRPC service.
#   core/    plain C++ library (no gRPC/protobuf)
#   proto/   kplan.v1 API and its generated stubs
#   server/  kplan-server; client/ the kplan CLI; tools/ table converters
# KPLAN_BUILD_SERVICE=OFF builds only core/ and its tests (no gRPC needed).

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(KPLAN_BUILD_SERVICE "Build the gRPC server, CLI and their tests" ON)
option(KPLAN_BUILD_TESTS "Build the test suite" ON)
option(KPLAN_BUILD_BENCH "Build the benchmarks" ON)
# The core folders whose tests, benchmarks and tools are built: "all", or a
# list (util, memory and budget always come too); a subset is handy while a
# module is being written. The folders' libraries are built as far as
# something links them (core/CMakeLists.txt).
set(KPLAN_MODULES "all" CACHE STRING
    "Core modules to build: all, or a list such as complexity;planning")
# A build tree configured when the default was this list keeps it in its
# cache, which would silently leave the newer folders' tests out.
if(KPLAN_MODULES STREQUAL "complexity;ctm;automaton;maps;planning")
  set(KPLAN_MODULES "all" CACHE STRING
      "Core modules to build: all, or a list such as complexity;planning" FORCE)
endif()

add_compile_options(-Wall -Wextra -Wno-unused-parameter)

# Sanitizer builds (see docs/reliability.md and CMakePresets.json):
# KPLAN_SANITIZE is a -fsanitize= list, "" (the default) for none. Every
# target, the server and CLI included, is instrumented, so integration tests
# run the real binaries under the sanitizer too.
set(KPLAN_SANITIZE "" CACHE STRING
    "Sanitizers for every target: \"\", \"address,undefined\" or \"thread\"")
if(KPLAN_SANITIZE)
  add_compile_options(-fsanitize=${KPLAN_SANITIZE} -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${KPLAN_SANITIZE})
  if(KPLAN_SANITIZE MATCHES "undefined")
    # A UB report must fail the run, not scroll past.
    add_compile_options(-fno-sanitize-recover=undefined)
    add_link_options(-fno-sanitize-recover=undefined)
  endif()
endif()

# Fuzz targets (tests/fuzz, libFuzzer): needs clang, e.g.
#   cmake -S . -B build-fuzz -DKPLAN_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++-14
# Everything is compiled with coverage instrumentation and ASan+UBSan; only
# the fuzz targets link libFuzzer's main. See tools/fuzz.sh.
option(KPLAN_FUZZ "Build the libFuzzer targets in tests/fuzz (clang only)" OFF)
if(KPLAN_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "KPLAN_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++-14)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined
                      -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(absl CONFIG REQUIRED)
find_package(spdlog CONFIG REQUIRED)
if(KPLAN_BUILD_SERVICE)
  find_package(Protobuf CONFIG QUIET)
  if(NOT Protobuf_FOUND)
    find_package(Protobuf REQUIRED)
  endif()
  find_package(gRPC CONFIG REQUIRED)
endif()

# Source-tree locations the tests and tools use as defaults. KPLAN_CTM_DIR
# is the checkout's own tables (tests pass it explicitly); no binary has it
# compiled in.
set(KPLAN_SOURCE_DIR ${CMAKE_SOURCE_DIR})
set(KPLAN_SHARED_DIR ${CMAKE_SOURCE_DIR}/../shared)
set(KPLAN_CTM_DIR ${PROJECT_SOURCE_DIR}/data/ctm)

# `cmake --install BUILD --prefix DIR` puts kplan-server, kplan and kplan-ctm
# in DIR/bin and the shipped tables in DIR/share/kplan/ctm (GNUInstallDirs).
# Component "runtime": the server, the CLI and the tables (what the image
# holds); "tools": kplan-ctm.
include(GNUInstallDirs)
set(KPLAN_INSTALL_CTM_DIR ${CMAKE_INSTALL_DATADIR}/kplan/ctm)
# kplan-server finds its default tables relative to its own folder
# (server/table_dirs.h): the installed ones, then, in a build tree, the
# checkout's. Both are relative paths: the trees can be moved.
file(RELATIVE_PATH KPLAN_INSTALLED_CTM_RELDIR ${CMAKE_INSTALL_FULL_BINDIR}
     ${CMAKE_INSTALL_FULL_DATADIR}/kplan/ctm)
set(KPLAN_CHECKOUT_CTM_RELDIR
    "$<PATH:RELATIVE_PATH,${KPLAN_CTM_DIR},$<TARGET_FILE_DIR:kplan-server>>")

add_subdirectory(core)
if(KPLAN_BUILD_SERVICE)
  add_subdirectory(proto)
  add_subdirectory(server)
  add_subdirectory(client)
endif()
add_subdirectory(tools)

if(KPLAN_BUILD_SERVICE)
  install(TARGETS kplan-server kplan
          RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
endif()
if(TARGET kplan-ctm)
  install(TARGETS kplan-ctm
          RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT tools)
endif()
install(DIRECTORY data/ctm/ DESTINATION ${KPLAN_INSTALL_CTM_DIR}
        COMPONENT runtime
        FILES_MATCHING PATTERN "*.kctm" PATTERN "*.tsv" PATTERN "README.md")

if(KPLAN_BUILD_TESTS)
  find_package(GTest CONFIG REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
if(KPLAN_FUZZ AND NOT KPLAN_BUILD_TESTS)
  # With tests on, tests/CMakeLists.txt adds it.
  add_subdirectory(tests/fuzz ${CMAKE_BINARY_DIR}/tests/fuzz)
endif()
if(KPLAN_BUILD_BENCH)
  find_package(benchmark CONFIG REQUIRED)
  add_subdirectory(bench)
endif()
