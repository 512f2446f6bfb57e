# kplan_service: maps kplan.v1 messages to core/ calls; owns limits and logs.
add_library(kplan_service STATIC
  admission.cc
  automaton_mapping.cc
  cached_values.cc
  estimator_mapping.cc
  memory_defaults.cc
  metrics.cc
  planner_service.cc
  planning_handlers.cc
  request_log.cc
  request_sizes.cc
  scap_handler.cc
  search_mapping.cc
  table_info.cc)
find_package(prometheus-cpp CONFIG REQUIRED)
target_link_libraries(kplan_service PUBLIC kplan_core kplan_proto spdlog::spdlog
  prometheus-cpp::pull)
target_compile_definitions(kplan_service PRIVATE KPLAN_VERSION="${PROJECT_VERSION}")

set(KPLAN_CTM_DIR "${PROJECT_SOURCE_DIR}/data/ctm" CACHE PATH
    "Default directory of CTM tables for kplan-server")
add_executable(kplan-server main.cc)
target_link_libraries(kplan-server PRIVATE kplan_service
  gRPC::grpc++_reflection absl::flags absl::flags_parse absl::flags_usage)
target_compile_definitions(kplan-server PRIVATE
  KPLAN_CTM_DIR="${KPLAN_CTM_DIR}" KPLAN_VERSION="${PROJECT_VERSION}")
