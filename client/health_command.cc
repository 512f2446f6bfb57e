// kplan health: grpc.health.v1 Check of the whole server ("" service).
// Prints the serving status (text: its name, or its number if this client
// does not know it; jsonl: the HealthCheckResponse); exit 0 only when
// SERVING, so it can serve as a container health check.
#include <cstdio>

#include "absl/strings/str_cat.h"
#include "client/channel.h"
#include "client/commands.h"
#include "client/output.h"
#include "grpc/health/v1/health.grpc.pb.h"

namespace kplan::client {
namespace {

int RunHealth(const CommonFlags& common, const std::vector<std::string>& args) {
  if (args.size() > 1) return UsageError("health takes at most a service name");
  grpc::health::v1::HealthCheckRequest request;
  if (!args.empty()) request.set_service(args[0]);
  auto stub = grpc::health::v1::Health::NewStub(MakeChannel(common));
  grpc::ClientContext context;
  SetDeadline(common, context);
  grpc::health::v1::HealthCheckResponse response;
  grpc::Status status = stub->Check(&context, request, &response);
  if (!status.ok()) return ReportError(status);
  using Response = grpc::health::v1::HealthCheckResponse;
  if (Jsonl()) {
    if (!PrintJsonLine(response)) return kExitFailure;
  } else {
    const std::string name =
        Response::ServingStatus_IsValid(response.status())
            ? Response::ServingStatus_Name(response.status())
            : absl::StrCat(response.status());
    std::printf("%s\n", name.c_str());
  }
  return response.status() == Response::SERVING ? kExitOk : kExitFailure;
}

}  // namespace

void AddHealthCommand(CommandLine& line) {
  Command& command =
      line.Add("health", "Check the server's health (exit 0 iff SERVING)");
  command.Runs(RunHealth);
  command.Args("SERVICE", "The service to check (default: the whole server)");
}

}  // namespace kplan::client
