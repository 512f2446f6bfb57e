// RequestLog: one structured log line per RPC, written when it finishes.
//
// Create one at the top of a handler; add fields as they become known; call
// Finish() with the status the handler returns: the one place where an
// absl::Status becomes the call's grpc::Status (ToGrpc). One per request;
// not shared across threads.
//
// Every string value may come from the caller (a table name), so the line
// never holds it raw: a value is written bare only when it is short and made
// of [A-Za-z0-9] and "-_.:/+@%[]", otherwise C-escaped, quoted and cut to 128
// bytes (QuoteIfNeeded in core/util/quote.h); the error message likewise, cut
// to 1 KiB. One request is one line, whatever it sent.
#ifndef KPLAN_SERVER_REQUEST_LOG_H_
#define KPLAN_SERVER_REQUEST_LOG_H_

#include <cstddef>
#include <string>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "grpcpp/grpcpp.h"
#include "server/metrics.h"

namespace kplan::server {

// Longest status message the server sends. The message travels in HTTP/2
// trailers, which gRPC refuses past a few KiB (the caller would see
// RESOURCE_EXHAUSTED "received initial metadata size exceeds limit" instead
// of the real error). Messages quote user strings bounded (core/util/
// quote.h); this cap is the last line of defence.
inline constexpr size_t kMaxStatusMessageBytes = 1024;

// absl::Status -> grpc::Status, keeping the code and the message (cut to
// kMaxStatusMessageBytes, see Truncate() in core/util/quote.h).
grpc::Status ToGrpc(const absl::Status& status);

class RequestLog {
 public:
  // `metrics` (optional) also counts the request and its latency.
  RequestLog(const grpc::ServerContext* context, const char* method,
             Metrics* metrics = nullptr);

  void Add(const char* key, int64_t value);
  void Add(const char* key, absl::string_view value);
  const char* method() const { return method_; }

  // Logs "method=... peer=... code=... latency_ms=... <fields>" and returns
  // ToGrpc(status), so handlers can `return log.Finish(status);`.
  grpc::Status Finish(const absl::Status& status);

 private:
  const char* method_;
  Metrics* metrics_;
  std::string peer_;
  std::string fields_;
  absl::Time start_;
};

}  // namespace kplan::server

#endif  // KPLAN_SERVER_REQUEST_LOG_H_
