# kplan_proto: C++ messages and gRPC stubs generated from proto/.
set(KPLAN_PROTOS
  kplan/v1/automaton.proto
  kplan/v1/complexity.proto
  kplan/v1/planning.proto
  kplan/v1/planner.proto
  kplan/v1/cli.proto
  grpc/health/v1/health.proto)

add_library(kplan_proto STATIC ${KPLAN_PROTOS})
target_link_libraries(kplan_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
set(KPLAN_PROTO_OUT ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${KPLAN_PROTO_OUT})
target_include_directories(kplan_proto PUBLIC ${KPLAN_PROTO_OUT})
protobuf_generate(TARGET kplan_proto LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${KPLAN_PROTO_OUT})
protobuf_generate(TARGET kplan_proto LANGUAGE grpc
  GENERATE_EXTENSIONS .grpc.pb.h .grpc.pb.cc
  PLUGIN protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${KPLAN_PROTO_OUT})
# Generated code is not ours to warn about.
target_compile_options(kplan_proto PRIVATE -w)
