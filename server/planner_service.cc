#include "server/planner_service.h"

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/time/time.h"
#include "core/budget/work_budget.h"
#include "core/complexity/symbols.h"
#include "core/util/quote.h"
#include "server/estimator_mapping.h"
#include "server/planning_handlers.h"
#include "server/request_log.h"
#include "server/request_sizes.h"
#include "server/table_info.h"

namespace kplan::server {

grpc::Status ToGrpc(const absl::Status& status) {
  if (status.ok()) return grpc::Status::OK;
  return grpc::Status(static_cast<grpc::StatusCode>(status.code()),
                      Truncate(status.message(), kMaxStatusMessageBytes));
}

PlannerService::PlannerService(const CtmTableSet* tables, ServerLimits limits,
                               CacheSizes caches, Metrics* metrics)
    : state_(tables, limits, caches, metrics) {}

grpc::Status PlannerService::Estimate(
    grpc::ServerContext* context, const v1::EstimateComplexityRequest& request,
    v1::EstimateComplexityResponse* response) const {
  const int n = request.sequences_size();
  if (n == 0) {
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                        "sequences must not be empty");
  }
  if (n > state_.limits.max_batch_sequences) {
    return grpc::Status(
        grpc::StatusCode::INVALID_ARGUMENT,
        absl::StrFormat("sequences has %d entries; the limit is %d per request",
                        n, state_.limits.max_batch_sequences));
  }
  absl::StatusOr<ResolvedEstimator> resolved =
      ResolveEstimator(request.estimator(), *state_.tables);
  if (!resolved.ok()) return ToGrpc(resolved.status());
  if (request.include_blocks() && resolved->bdm == nullptr) {
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                        "include_blocks needs a BDM estimator, got LZ76");
  }
  if (absl::Status s = CheckResponseBytes(
          EstimateResponseBytes(
              request.sequences(),
              request.include_blocks() ? resolved->bdm->config().block : 0),
          state_.limits, "the response",
          "the sequences or leave include_blocks unset");
      !s.ok()) {
    return ToGrpc(s);
  }
  WorkBudget budget(
      WorkLimits{.deadline = absl::FromChrono(context->deadline())}, nullptr,
      [context] { return context->IsCancelled(); });
  const int alphabet = resolved->estimator->alphabet();
  std::vector<BdmTerm> terms;
  std::vector<Symbol> symbols;
  for (int i = 0; i < n; ++i) {
    if (absl::Status s = budget.Check(); !s.ok()) return ToGrpc(s);
    const std::string& digits = request.sequences(i);
    if (digits.empty()) {
      return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                          absl::StrFormat("sequences[%d] is empty", i));
    }
    if (digits.size() >
        static_cast<size_t>(state_.limits.max_sequence_length)) {
      return grpc::Status(
          grpc::StatusCode::INVALID_ARGUMENT,
          absl::StrFormat("sequences[%d] has %d symbols; the limit is %d", i,
                          digits.size(), state_.limits.max_sequence_length));
    }
    if (absl::Status s = ParseDigits(digits, alphabet, &symbols); !s.ok()) {
      return grpc::Status(
          grpc::StatusCode::INVALID_ARGUMENT,
          absl::StrFormat(
              "sequences[%d]: %s of %s", i, s.message(),
              resolved->bdm != nullptr
                  ? absl::StrCat("table ", resolved->bdm->table().name())
                  : std::string("the LZ76 estimator")));
    }
    v1::ComplexityResult* result = response->add_results();
    if (request.include_blocks()) {
      absl::StatusOr<double> value = resolved->bdm->Estimate(symbols, &terms);
      if (!value.ok()) return ToGrpc(value.status());
      result->set_value(*value);
      for (const BdmTerm& t : terms) {
        v1::BlockTerm* term = result->add_blocks();
        term->set_block(t.block);
        term->set_count(t.count);
        term->set_ctm_bits(t.ctm_bits);
      }
    } else if (resolved->bdm != nullptr) {
      result->set_value(resolved->bdm->EstimateUnchecked(symbols));
    } else {
      absl::StatusOr<double> value = resolved->estimator->Estimate(symbols);
      if (!value.ok()) return ToGrpc(value.status());
      result->set_value(*value);
    }
  }
  *response->mutable_estimator() = std::move(resolved->effective);
  return grpc::Status::OK;
}

grpc::Status PlannerService::EstimateComplexity(
    grpc::ServerContext* context, const v1::EstimateComplexityRequest* request,
    v1::EstimateComplexityResponse* response) {
  RequestLog log(context, "EstimateComplexity", state_.metrics);
  log.Add("sequences", request->sequences_size());
  if (!request->estimator().table().empty()) {
    log.Add("table", request->estimator().table());
  }
  grpc::Status status = Estimate(context, *request, response);
  if (!status.ok()) response->Clear();
  return log.Finish(status);
}

grpc::Status PlannerService::ListTables(grpc::ServerContext* context,
                                        const v1::ListTablesRequest* request,
                                        v1::ListTablesResponse* response) {
  RequestLog log(context, "ListTables", state_.metrics);
  for (const auto& table : state_.tables->List()) {
    FillTableInfo(*table, response->add_tables());
  }
  log.Add("tables", response->tables_size());
  return log.Finish(grpc::Status::OK);
}

grpc::Status PlannerService::GetServerInfo(
    grpc::ServerContext* context, const v1::GetServerInfoRequest* request,
    v1::GetServerInfoResponse* response) {
  RequestLog log(context, "GetServerInfo", state_.metrics);
  response->set_version(KPLAN_VERSION);
  for (const auto& table : state_.tables->List()) {
    FillTableInfo(*table, response->add_tables());
  }
  const ServerLimits& l = state_.limits;
  v1::ServerLimits* limits = response->mutable_limits();
  limits->set_max_batch_sequences(l.max_batch_sequences);
  limits->set_max_sequence_length(l.max_sequence_length);
  limits->set_max_message_bytes(l.max_message_bytes);
  limits->set_max_automaton_size(l.max_automaton_size);
  limits->set_max_results(l.max_results);
  limits->set_max_nodes(l.max_nodes);
  limits->set_max_memory_bytes(l.max_memory_bytes);
  limits->set_max_concurrent_searches(l.max_concurrent_searches);
  limits->set_max_server_memory_bytes(l.max_server_memory_bytes);
  limits->set_max_response_bytes(l.max_response_bytes);
  return log.Finish(grpc::Status::OK);
}

grpc::Status PlannerService::SolveOptimal(
    grpc::ServerContext* context, const v1::SolveOptimalRequest* request,
    v1::SolveOptimalResponse* response) {
  RequestLog log(context, "SolveOptimal", state_.metrics);
  grpc::Status status =
      HandleSolveOptimal(state_, context, *request, response, log);
  if (!status.ok()) response->Clear();
  return log.Finish(status);
}

grpc::Status PlannerService::Cops(
    grpc::ServerContext* context, const v1::CopsRequest* request,
    grpc::ServerWriter<v1::CopsResponse>* writer) {
  RequestLog log(context, "Cops", state_.metrics);
  return log.Finish(HandleCops(state_, context, *request, writer, log));
}

grpc::Status PlannerService::Scap(
    grpc::ServerContext* context, const v1::ScapRequest* request,
    grpc::ServerWriter<v1::ScapResponse>* writer) {
  RequestLog log(context, "Scap", state_.metrics);
  return log.Finish(HandleScap(state_, context, *request, writer, log));
}

grpc::Status PlannerService::Plan(
    grpc::ServerContext* context, const v1::PlanRequest* request,
    grpc::ServerWriter<v1::PlanResponse>* writer) {
  RequestLog log(context, "Plan", state_.metrics);
  return log.Finish(HandlePlan(state_, context, *request, writer, log));
}

}  // namespace kplan::server
