// PlannerService: the kplan.v1.Planner gRPC service.
//
// In the manner of gRPC's route_guide, each RPC method is its handler: it
// maps the request to core's request specs (mapping.h; errors name the
// field), refuses what does not fit the server's limits before any work,
// admits the request by its cost (a search slot, its memory: ServerState),
// runs core/ under the request's one WorkBudget and writes what the work
// emits, then maps the result back. A search stream writes each sequence as
// it is found and a Progress event every progress interval; writes block
// while the client is not reading (HTTP/2 flow control), which pauses the
// work instead of buffering results without bound, and a failed write
// cancels it. Shared state lives in a ServerState whose members are
// immutable or thread-safe, so handlers run concurrently on gRPC's threads.
#ifndef KPLAN_SERVER_PLANNER_SERVICE_H_
#define KPLAN_SERVER_PLANNER_SERVICE_H_

#include "absl/status/status.h"
#include "core/complexity/ctm_table_set.h"
#include "kplan/v1/planner.grpc.pb.h"
#include "server/metrics.h"
#include "server/request_log.h"
#include "server/server_state.h"

namespace kplan::server {

struct ValidSearch;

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

 private:
  // What Cops and Plan share: the request checked, and the search admitted,
  // built from the caches and streamed.
  template <typename Request>
  absl::StatusOr<ValidSearch> CheckSearchRequest(const Request& request,
                                                 SearchMode mode, double beta);
  template <typename Response>
  absl::Status StreamSearch(grpc::ServerContext* context, ValidSearch& valid,
                            grpc::ServerWriter<Response>* writer,
                            RequestLog& log);

  ServerState state_;
};

}  // namespace kplan::server

#endif  // KPLAN_SERVER_PLANNER_SERVICE_H_
