find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME deploy_files_agree
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_deploy.py
          ${PROJECT_SOURCE_DIR})
add_test(NAME deploy_ctm_build_manifests
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_ctm_build.py
          ${PROJECT_SOURCE_DIR})
