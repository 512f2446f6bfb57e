// How kplan prints. `--format text` is for people; `--format jsonl` prints
// every result as one line of protobuf's JSON mapping of a message (the
// service's own responses, or the CLI's wrappers in kplan/v1/cli.proto), and
// a failure as one CliError line on stderr. Exit codes: 0 success, 1 the
// server or the RPC failed, 2 bad usage (any flag or argument error).
#ifndef KPLAN_CLIENT_OUTPUT_H_
#define KPLAN_CLIENT_OUTPUT_H_

#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "google/protobuf/message.h"
#include "grpcpp/support/status.h"

namespace kplan::client {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitUsage = 2;

// Whether results and errors print as JSON lines (--format jsonl); set once
// the command line is parsed, text until then.
bool Jsonl();
void SetJsonl(bool jsonl);

// `message` in protobuf's JSON mapping on one line, with the .proto field
// names and every field (also those at their default): 64-bit integers as
// strings, non-finite doubles as "Infinity", "-Infinity", "NaN", enums by
// name (by number when unknown).
absl::StatusOr<std::string> JsonLine(const google::protobuf::Message& message);

// Prints JsonLine(message) and a newline to stdout and flushes. If the
// message cannot be printed (a string that is not UTF-8), reports the error
// and returns false.
bool PrintJsonLine(const google::protobuf::Message& message);

// Reports a failed RPC on stderr, "kplan: CODE: message" in text or a
// CliError line in jsonl; returns kExitFailure.
int ReportError(const grpc::Status& status);
// The same for an error of the client itself (not bad usage).
int ReportError(const absl::Status& status);
// Reports bad usage on stderr, "kplan: message" in text or a CliError line
// with code INVALID_ARGUMENT in jsonl; returns kExitUsage.
int UsageError(const std::string& message);

// A note for people on stderr ("kplan: note"); nothing in jsonl, whose
// stderr carries only a CliError.
void Note(const std::string& text);

}  // namespace kplan::client

#endif  // KPLAN_CLIENT_OUTPUT_H_
