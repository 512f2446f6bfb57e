#include "client/channel.h"

#include <chrono>
#include <cstdio>

#include "absl/flags/flag.h"

ABSL_FLAG(std::string, server, "localhost:50051", "kplan-server address");
ABSL_FLAG(int, timeout_ms, 30000, "Deadline of each RPC, in milliseconds");

namespace kplan::client {
namespace {

const char* CodeName(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::CANCELLED:
      return "CANCELLED";
    case grpc::StatusCode::INVALID_ARGUMENT:
      return "INVALID_ARGUMENT";
    case grpc::StatusCode::DEADLINE_EXCEEDED:
      return "DEADLINE_EXCEEDED";
    case grpc::StatusCode::NOT_FOUND:
      return "NOT_FOUND";
    case grpc::StatusCode::RESOURCE_EXHAUSTED:
      return "RESOURCE_EXHAUSTED";
    case grpc::StatusCode::FAILED_PRECONDITION:
      return "FAILED_PRECONDITION";
    case grpc::StatusCode::UNIMPLEMENTED:
      return "UNIMPLEMENTED";
    case grpc::StatusCode::INTERNAL:
      return "INTERNAL";
    case grpc::StatusCode::UNAVAILABLE:
      return "UNAVAILABLE";
    default:
      return "ERROR";
  }
}

}  // namespace

std::shared_ptr<grpc::Channel> MakeChannel() {
  return grpc::CreateChannel(absl::GetFlag(FLAGS_server),
                             grpc::InsecureChannelCredentials());
}

void SetDeadline(grpc::ClientContext& context) {
  context.set_deadline(
      std::chrono::system_clock::now() +
      std::chrono::milliseconds(absl::GetFlag(FLAGS_timeout_ms)));
}

int ReportError(const grpc::Status& status) {
  std::fprintf(stderr, "kplan: %s: %s\n", CodeName(status.error_code()),
               status.error_message().c_str());
  return kExitFailure;
}

int UsageError(const std::string& message) {
  std::fprintf(stderr, "kplan: %s\n", message.c_str());
  return kExitUsage;
}

}  // namespace kplan::client
