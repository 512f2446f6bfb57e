# Command-line tools. Each subfolder builds one binary into build/bin.
foreach(tool ctm maps)
  if(tool IN_LIST KPLAN_MODULES_BUILT AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${tool}/CMakeLists.txt)
    add_subdirectory(${tool})
  endif()
endforeach()
