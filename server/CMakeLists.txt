# kplan_service: maps kplan.v1 messages to core/ calls; owns limits and logs.
add_library(kplan_service STATIC
  mapping.cc
  metrics.cc
  planner_service.cc
  request_log.cc
  server_state.cc)
find_package(prometheus-cpp CONFIG REQUIRED)
# The core folders a request reaches; never core/ctm, the offline CTM builder
# (tests/structure checks the binary).
target_link_libraries(kplan_service PUBLIC kplan_requests kplan_planning kplan_maps
  kplan_automaton kplan_complexity kplan_cache kplan_budget kplan_memory kplan_util
  kplan_proto spdlog::spdlog prometheus-cpp::pull absl::flat_hash_map
  absl::synchronization absl::status absl::statusor absl::strings)
target_compile_definitions(kplan_service PRIVATE KPLAN_VERSION="${PROJECT_VERSION}")

# Where kplan-server finds its tables without --ctm_dir (server/table_dirs.h):
# paths relative to the folder of its executable, never absolute ones, so
# that an installed or a build tree can be moved. First the installed tables
# (bin/ -> share/kplan/ctm), then the checkout's data/ctm seen from the
# binary's folder in this build tree.
add_library(kplan_table_dirs STATIC table_dirs.cc)
target_link_libraries(kplan_table_dirs PUBLIC kplan_complexity absl::status
  absl::statusor absl::strings)

add_executable(kplan-server main.cc)
target_link_libraries(kplan-server PRIVATE kplan_service kplan_table_dirs
  gRPC::grpc++_reflection absl::flags absl::flags_parse absl::flags_usage)
target_compile_definitions(kplan-server PRIVATE
  KPLAN_INSTALLED_CTM_RELDIR="${KPLAN_INSTALLED_CTM_RELDIR}"
  KPLAN_CHECKOUT_CTM_RELDIR="${KPLAN_CHECKOUT_CTM_RELDIR}"
  KPLAN_VERSION="${PROJECT_VERSION}")
