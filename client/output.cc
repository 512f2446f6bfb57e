#include "client/output.h"

#include <cstdio>

#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "google/protobuf/util/json_util.h"
#include "kplan/v1/cli.pb.h"

namespace kplan::client {
namespace {

// Set by the command line once parsed.
bool json_lines = false;

// Prints the error as text or as a CliError line; returns `exit_status`.
int PrintError(absl::StatusCode code, absl::string_view message,
               int exit_status, bool usage) {
  if (Jsonl()) {
    v1::CliError error;
    error.set_code(absl::StatusCodeToString(code));
    error.set_code_number(static_cast<int>(code));
    error.set_message(std::string(message));
    error.set_exit_status(exit_status);
    absl::StatusOr<std::string> line = JsonLine(error);
    if (line.ok()) {
      std::fprintf(stderr, "%s\n", line->c_str());
      return exit_status;
    }
    // Not UTF-8: the message is the only string, so say that instead.
    error.set_message(absl::StrCat(
        "(the message is not valid UTF-8: ", line.status().message(), ")"));
    line = JsonLine(error);
    std::fprintf(stderr, "%s\n", line.ok() ? line->c_str() : "{}");
    return exit_status;
  }
  if (usage) {
    std::fprintf(stderr, "kplan: %s\n", std::string(message).c_str());
  } else {
    std::fprintf(stderr, "kplan: %s: %s\n",
                 absl::StatusCodeToString(code).c_str(),
                 std::string(message).c_str());
  }
  return exit_status;
}

}  // namespace

bool Jsonl() { return json_lines; }

void SetJsonl(bool on) { json_lines = on; }

absl::StatusOr<std::string> JsonLine(const google::protobuf::Message& message) {
  google::protobuf::util::JsonPrintOptions options;
  options.preserve_proto_field_names = true;
  options.always_print_primitive_fields = true;
  options.add_whitespace = false;
  std::string out;
  const auto status =
      google::protobuf::util::MessageToJsonString(message, &out, options);
  if (!status.ok()) {
    return absl::InternalError(absl::StrCat("cannot print a ",
                                            message.GetTypeName(),
                                            " as JSON: ", status.ToString()));
  }
  return out;
}

bool PrintJsonLine(const google::protobuf::Message& message) {
  absl::StatusOr<std::string> line = JsonLine(message);
  if (!line.ok()) {
    ReportError(line.status());
    return false;
  }
  std::fwrite(line->data(), 1, line->size(), stdout);
  std::fputc('\n', stdout);
  std::fflush(stdout);
  return true;
}

int ReportError(const grpc::Status& status) {
  // gRPC and Abseil share the canonical code numbering.
  return PrintError(static_cast<absl::StatusCode>(status.error_code()),
                    status.error_message(), kExitFailure, /*usage=*/false);
}

int ReportError(const absl::Status& status) {
  return PrintError(status.code(), status.message(), kExitFailure,
                    /*usage=*/false);
}

int UsageError(const std::string& message) {
  return PrintError(absl::StatusCode::kInvalidArgument, message, kExitUsage,
                    /*usage=*/true);
}

void Note(const std::string& text) {
  if (!Jsonl()) std::fprintf(stderr, "kplan: %s\n", text.c_str());
}

}  // namespace kplan::client
