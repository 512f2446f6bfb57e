# Sharded CTM builds (docs/ctm-build.md): tools/ctm/build_sharded.sh, and the
# shard and merge commands of the Kubernetes Jobs in deploy/k8s/ctm-build run
# as local processes, give the one-process table byte for byte, also when a
# shard was stopped and resumed from its checkpoint.
if(TARGET kplan-ctm)
  find_package(Python3 COMPONENTS Interpreter REQUIRED)
  add_test(NAME ctm_shards_local_twin
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_build_sharded.sh
            $<TARGET_FILE:kplan-ctm> ${PROJECT_SOURCE_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/twin)
  add_test(NAME ctm_shards_job_commands
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_job_commands.py
            $<TARGET_FILE:kplan-ctm> ${PROJECT_SOURCE_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/job)
  set_tests_properties(ctm_shards_local_twin ctm_shards_job_commands
    PROPERTIES TIMEOUT 600)
  kplan_sanitizer_env()
endif()
