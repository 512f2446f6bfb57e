#include "server/request_log.h"

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "core/util/quote.h"
#include "server/planner_service.h"
#include "spdlog/spdlog.h"

namespace kplan::server {
namespace {

// gRPC and Abseil share the canonical code numbering.
std::string CodeName(grpc::StatusCode code) {
  return absl::StatusCodeToString(static_cast<absl::StatusCode>(code));
}

}  // namespace

RequestLog::RequestLog(const grpc::ServerContext* context, const char* method,
                       Metrics* metrics)
    : method_(method),
      metrics_(metrics),
      peer_(context->peer()),
      start_(absl::Now()) {}

void RequestLog::Add(const char* key, int64_t value) {
  absl::StrAppend(&fields_, " ", key, "=", value);
}

void RequestLog::Add(const char* key, absl::string_view value) {
  absl::StrAppend(&fields_, " ", key, "=", QuoteIfNeeded(value));
}

grpc::Status RequestLog::Finish(const grpc::Status& status) {
  const absl::Duration elapsed = absl::Now() - start_;
  const double ms = absl::ToDoubleMilliseconds(elapsed);
  if (metrics_ != nullptr) {
    metrics_->RecordRequest(method_, CodeName(status.error_code()),
                            absl::ToDoubleSeconds(elapsed));
  }
  if (status.ok()) {
    spdlog::info("method={} peer={} code=OK latency_ms={:.3f}{}", method_,
                 QuoteIfNeeded(peer_), ms, fields_);
    return status;
  }
  spdlog::warn("method={} peer={} code={} latency_ms={:.3f}{} error={}",
               method_, QuoteIfNeeded(peer_), CodeName(status.error_code()), ms,
               fields_, Quote(status.error_message(), kMaxStatusMessageBytes));
  if (status.error_message().size() <= kMaxStatusMessageBytes) return status;
  return grpc::Status(status.error_code(),
                      Truncate(status.error_message(), kMaxStatusMessageBytes),
                      status.error_details());
}

}  // namespace kplan::server
