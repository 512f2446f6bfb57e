// PlannerService: the kplan.v1.Planner gRPC service.
//
// A thin layer in the manner of gRPC's route_guide: each handler checks the
// request against the server's limits, converts messages to core/ types,
// calls core/, and converts the result back; streaming handlers loop "while
// there is a result and the client has not cancelled". Shared state (tables,
// limits, caches, search slots) lives in a ServerState whose members are
// immutable or thread-safe, so handlers run concurrently on gRPC's threads.
#ifndef KPLAN_SERVER_PLANNER_SERVICE_H_
#define KPLAN_SERVER_PLANNER_SERVICE_H_

#include <cstddef>
#include <memory>

#include "core/complexity/ctm_table_set.h"
#include "kplan/v1/planner.grpc.pb.h"
#include "server/server_limits.h"
#include "server/server_state.h"

namespace kplan::server {

class PlannerService final : public v1::Planner::Service {
 public:
  // `tables` and `metrics` must outlive the service; the tables must not
  // change while it runs.
  PlannerService(const CtmTableSet* tables, ServerLimits limits,
                 CacheSizes caches, Metrics* metrics);

  grpc::Status EstimateComplexity(
      grpc::ServerContext* context,
      const v1::EstimateComplexityRequest* request,
      v1::EstimateComplexityResponse* response) override;
  grpc::Status ListTables(grpc::ServerContext* context,
                          const v1::ListTablesRequest* request,
                          v1::ListTablesResponse* response) override;
  grpc::Status GetServerInfo(grpc::ServerContext* context,
                             const v1::GetServerInfoRequest* request,
                             v1::GetServerInfoResponse* response) override;
  grpc::Status SolveOptimal(grpc::ServerContext* context,
                            const v1::SolveOptimalRequest* request,
                            v1::SolveOptimalResponse* response) override;
  grpc::Status Cops(grpc::ServerContext* context,
                    const v1::CopsRequest* request,
                    grpc::ServerWriter<v1::CopsResponse>* writer) override;
  grpc::Status Scap(grpc::ServerContext* context,
                    const v1::ScapRequest* request,
                    grpc::ServerWriter<v1::ScapResponse>* writer) override;
  grpc::Status Plan(grpc::ServerContext* context,
                    const v1::PlanRequest* request,
                    grpc::ServerWriter<v1::PlanResponse>* writer) override;

  const ServerState& state() const { return state_; }

 private:
  // Polls the call's deadline and cancellation between sequences.
  grpc::Status Estimate(grpc::ServerContext* context,
                        const v1::EstimateComplexityRequest& request,
                        v1::EstimateComplexityResponse* response) const;

  ServerState state_;
};

// Longest status message the server sends. The message travels in HTTP/2
// trailers, which gRPC refuses past a few KiB (the caller would see
// RESOURCE_EXHAUSTED "received initial metadata size exceeds limit" instead
// of the real error). Messages quote user strings bounded (core/util/
// quote.h); this cap is the last line of defence.
inline constexpr size_t kMaxStatusMessageBytes = 1024;

// absl::Status -> grpc::Status, keeping the code and the message (cut to
// kMaxStatusMessageBytes, see Truncate() in core/util/quote.h).
grpc::Status ToGrpc(const absl::Status& status);

}  // namespace kplan::server

#endif  // KPLAN_SERVER_PLANNER_SERVICE_H_
