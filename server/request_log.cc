#include "server/request_log.h"

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "core/util/quote.h"
#include "spdlog/spdlog.h"

namespace kplan::server {

grpc::Status ToGrpc(const absl::Status& status) {
  if (status.ok()) return grpc::Status::OK;
  // gRPC and Abseil share the canonical code numbering.
  return grpc::Status(static_cast<grpc::StatusCode>(status.code()),
                      Truncate(status.message(), kMaxStatusMessageBytes));
}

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

grpc::Status RequestLog::Finish(const absl::Status& status) {
  const absl::Duration elapsed = absl::Now() - start_;
  const double ms = absl::ToDoubleMilliseconds(elapsed);
  const std::string code = absl::StatusCodeToString(status.code());
  if (metrics_ != nullptr) {
    metrics_->RecordRequest(method_, code, absl::ToDoubleSeconds(elapsed));
  }
  if (status.ok()) {
    spdlog::info("method={} peer={} code=OK latency_ms={:.3f}{}", method_,
                 QuoteIfNeeded(peer_), ms, fields_);
  } else {
    spdlog::warn("method={} peer={} code={} latency_ms={:.3f}{} error={}",
                 method_, QuoteIfNeeded(peer_), code, ms, fields_,
                 Quote(status.message(), kMaxStatusMessageBytes));
  }
  return ToGrpc(status);
}

}  // namespace kplan::server
