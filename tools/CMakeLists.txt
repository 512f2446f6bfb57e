# Command-line tools. Each subfolder builds one binary into build/bin.
add_executable(kplan-ctm-convert ctm_convert.cc)
target_link_libraries(kplan-ctm-convert PRIVATE kplan_core)
foreach(tool ctm)
  if(tool IN_LIST KPLAN_MODULES AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${tool}/CMakeLists.txt)
    add_subdirectory(${tool})
  endif()
endforeach()
