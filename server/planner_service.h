// PlannerService: the kplan.v1.Planner gRPC service.
//
// A thin layer in the manner of gRPC's route_guide: each handler checks the
// request against the server's limits, converts messages to core/ types,
// calls core/, and converts the result back. It holds only read-only state
// (the CTM tables and the limits), so handlers run concurrently on gRPC's
// threads without locks.
#ifndef KPLAN_SERVER_PLANNER_SERVICE_H_
#define KPLAN_SERVER_PLANNER_SERVICE_H_

#include <memory>

#include "core/complexity/ctm_table_set.h"
#include "kplan/v1/planner.grpc.pb.h"
#include "server/server_limits.h"

namespace kplan::server {

class PlannerService final : public v1::Planner::Service {
 public:
  // `tables` must outlive the service and not change while it runs.
  PlannerService(const CtmTableSet* tables, ServerLimits limits);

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

 private:
  grpc::Status Estimate(const v1::EstimateComplexityRequest& request,
                        v1::EstimateComplexityResponse* response) const;

  const CtmTableSet* tables_;
  const ServerLimits limits_;
};

// absl::Status -> grpc::Status, keeping the code and message.
grpc::Status ToGrpc(const absl::Status& status);

}  // namespace kplan::server

#endif  // KPLAN_SERVER_PLANNER_SERVICE_H_
