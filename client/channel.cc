#include "client/channel.h"

#include <chrono>
#include <cstdio>

#include "absl/flags/flag.h"
#include "absl/status/status.h"

ABSL_FLAG(std::string, server, "localhost:50051", "kplan-server address");
ABSL_FLAG(int, timeout_ms, 30000, "Deadline of each RPC, in milliseconds");

namespace kplan::client {
namespace {

// gRPC and Abseil share the canonical code numbering.
std::string CodeName(grpc::StatusCode code) {
  return absl::StatusCodeToString(static_cast<absl::StatusCode>(code));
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
  std::fprintf(stderr, "kplan: %s: %s\n", CodeName(status.error_code()).c_str(),
               status.error_message().c_str());
  return kExitFailure;
}

int UsageError(const std::string& message) {
  std::fprintf(stderr, "kplan: %s\n", message.c_str());
  return kExitUsage;
}

}  // namespace kplan::client
