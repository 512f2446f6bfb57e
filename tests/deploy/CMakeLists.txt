find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME deploy_files_agree
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_deploy.py
          ${PROJECT_SOURCE_DIR})
