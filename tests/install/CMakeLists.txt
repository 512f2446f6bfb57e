# The install step and where kplan-server finds its tables.
#   table_dirs_test: the folder search of server/table_dirs.h.
#   install_relocated: `cmake --install` of this build into a temp prefix,
#     moved elsewhere, then the moved server and CLI run for real (see
#     install_test.py). It installs what this build has built, so the
#     runtime and tools targets must be built first (the default build is).

kplan_add_test(table_dirs_test SOURCES table_dirs_test.cc
  LIBS kplan_table_dirs)

find_package(Python3 COMPONENTS Interpreter REQUIRED)
set(install_binaries kplan-server kplan)
foreach(tool kplan-ctm kplan-mapgen)
  if(TARGET ${tool})
    list(APPEND install_binaries ${tool})
  endif()
endforeach()
list(JOIN install_binaries "," install_binaries)
add_test(NAME install_relocated
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/install_test.py
          --cmake=${CMAKE_COMMAND}
          --build_dir=${CMAKE_BINARY_DIR}
          --source_dir=${KPLAN_SOURCE_DIR}
          --server=$<TARGET_FILE:kplan-server>
          --checkout_reldir=${KPLAN_CHECKOUT_CTM_RELDIR}
          --binaries=${install_binaries})
set_tests_properties(install_relocated PROPERTIES TIMEOUT 300 LABELS install)

# Sanitizer builds: the installed servers get the suite's options.
kplan_sanitizer_env()
