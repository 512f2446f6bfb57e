// The planning RPCs of kplan.v1.Planner, as functions of the shared
// ServerState: each maps the request to core types (errors name the field),
// takes shared precomputed objects from the caches, runs core/, and maps the
// results back. PlannerService forwards to them.
#ifndef KPLAN_SERVER_PLANNING_HANDLERS_H_
#define KPLAN_SERVER_PLANNING_HANDLERS_H_

#include "grpcpp/grpcpp.h"
#include "kplan/v1/planning.pb.h"
#include "server/request_log.h"
#include "server/server_state.h"

namespace kplan::server {

// Counts one search in kplan_active_searches while alive.
class ActiveSearch {
 public:
  explicit ActiveSearch(Metrics* metrics) : metrics_(metrics) {
    metrics_->active_searches().Increment();
  }
  ~ActiveSearch() { metrics_->active_searches().Decrement(); }
  ActiveSearch(const ActiveSearch&) = delete;
  ActiveSearch& operator=(const ActiveSearch&) = delete;

 private:
  Metrics* metrics_;
};

grpc::Status HandleSolveOptimal(ServerState& state,
                                grpc::ServerContext* context,
                                const v1::SolveOptimalRequest& request,
                                v1::SolveOptimalResponse* response,
                                RequestLog& log);
grpc::Status HandleCops(ServerState& state, grpc::ServerContext* context,
                        const v1::CopsRequest& request,
                        grpc::ServerWriter<v1::CopsResponse>* writer,
                        RequestLog& log);
grpc::Status HandlePlan(ServerState& state, grpc::ServerContext* context,
                        const v1::PlanRequest& request,
                        grpc::ServerWriter<v1::PlanResponse>* writer,
                        RequestLog& log);
grpc::Status HandleScap(ServerState& state, grpc::ServerContext* context,
                        const v1::ScapRequest& request,
                        grpc::ServerWriter<v1::ScapResponse>* writer,
                        RequestLog& log);

}  // namespace kplan::server

#endif  // KPLAN_SERVER_PLANNING_HANDLERS_H_
