// Scap: stage-wise complexity-aware dynamic programming (hard and soft).
#include <cmath>
#include <limits>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/time/clock.h"
#include "core/planning/scap.h"
#include "server/automaton_mapping.h"
#include "server/estimator_mapping.h"
#include "server/planner_service.h"
#include "server/planning_handlers.h"
#include "server/search_mapping.h"

namespace kplan::server {
namespace {

constexpr int kDefaultStageLength = 12;
constexpr double kDefaultMargin = 2.0;

grpc::Status Invalid(const std::string& message) {
  return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, message);
}

// One value for every stage or one per stage.
absl::StatusOr<std::vector<double>> PerStage(
    const google::protobuf::RepeatedField<double>& values, int stages,
    const char* field, bool allow_infinity) {
  if (values.size() != 1 && values.size() != stages) {
    return absl::InvalidArgumentError(
        absl::StrFormat("%s must have 1 entry (for every stage) or %d (one "
                        "per stage), got %d",
                        field, stages, values.size()));
  }
  std::vector<double> out(stages, values[0]);
  if (values.size() == stages) out.assign(values.begin(), values.end());
  for (int k = 0; k < stages; ++k) {
    const double v = out[k];
    if (std::isnan(v) || v < 0 || (!allow_infinity && std::isinf(v))) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "%s[%d] must be %s, got %g", field, k,
          allow_infinity ? ">= 0 (or +inf)" : "finite and >= 0", v));
    }
  }
  return out;
}

std::string ClassesKey(const BdmEstimator& e, int actions, int length) {
  const BdmConfig& c = e.config();
  return absl::StrCat(e.table().name(), "|", PartitionName(c.partition), "|",
                      c.block, "|", c.min_length, "|", c.shift, "|", actions,
                      "|", length);
}

absl::StatusOr<std::shared_ptr<const StageClasses>> Classes(
    ServerState& state, const BdmEstimator& estimator, int actions,
    int length) {
  return state.classes_cache.GetOrCompute(
      ClassesKey(estimator, actions, length),
      [&]() -> absl::StatusOr<std::shared_ptr<const StageClasses>> {
        absl::StatusOr<StageClasses> c =
            StageClasses::Create(estimator, actions, length);
        if (!c.ok()) return c.status();
        return std::make_shared<const StageClasses>(*std::move(c));
      },
      [](const StageClasses& c) { return c.bytes(); });
}

absl::StatusOr<std::shared_ptr<const AdmissibleSet>> Admissible(
    ServerState& state, const ResolvedEstimator& estimator, int actions,
    int length, double limit, const v1::ScapHard& hard) {
  const bool search = hard.method() == v1::ADMISSIBLE_METHOD_SEARCH;
  const double margin = hard.has_margin() ? hard.margin() : kDefaultMargin;
  const std::string key =
      absl::StrCat(ClassesKey(*estimator.bdm, actions, length), "|", limit,
                   search ? absl::StrCat("|search|", margin) : "");
  return state.admissible_cache.GetOrCompute(
      key,
      [&]() -> absl::StatusOr<std::shared_ptr<const AdmissibleSet>> {
        absl::StatusOr<AdmissibleSet> set;
        if (search) {
          set = AdmissibleSet::Search(
              estimator.table, estimator.bdm->config(), actions, length, limit,
              AdmissibleSearch::kMargin, margin, state.limits.max_nodes);
        } else {
          absl::StatusOr<std::shared_ptr<const StageClasses>> classes =
              Classes(state, *estimator.bdm, actions, length);
          if (!classes.ok()) return classes.status();
          set = AdmissibleSet::FromClasses(**classes, limit);
        }
        if (!set.ok()) return set.status();
        return std::make_shared<const AdmissibleSet>(*std::move(set));
      },
      [](const AdmissibleSet& s) { return s.bytes(); });
}

}  // namespace

grpc::Status HandleScap(ServerState& state, grpc::ServerContext* context,
                        const v1::ScapRequest& request,
                        grpc::ServerWriter<v1::ScapResponse>* writer,
                        RequestLog& log) {
  SearchSlots::Lease lease(&state.slots);
  if (!lease.ok()) {
    return grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                        absl::StrFormat("%d searches are running, this "
                                        "server's limit "
                                        "(--max_concurrent_searches)",
                                        state.slots.capacity()));
  }
  ActiveSearch active(state.metrics);
  const absl::Time start_time = absl::Now();
  absl::StatusOr<ResolvedAutomaton> automaton =
      ResolveAutomaton(request.automaton(), state.limits);
  if (!automaton.ok()) return ToGrpc(automaton.status());
  const Automaton& m = *automaton->automaton;
  if (request.estimator().kind() == v1::ESTIMATOR_KIND_LZ76) {
    return Invalid("estimator.kind: Scap needs BDM, got LZ76");
  }
  absl::StatusOr<ResolvedEstimator> estimator =
      ResolveEstimator(request.estimator(), *state.tables);
  if (!estimator.ok()) return ToGrpc(estimator.status());
  if (estimator->table->alphabet() < m.num_actions()) {
    return Invalid(absl::StrFormat(
        "estimator.table %s has alphabet %d, fewer symbols than the "
        "automaton's %d actions",
        estimator->table->name(), estimator->table->alphabet(),
        m.num_actions()));
  }
  const int l =
      request.has_stage_length() ? request.stage_length() : kDefaultStageLength;
  if (l < 1 || l > StageClasses::kMaxLength) {
    return Invalid(absl::StrFormat("stage_length must be in 1..%d, got %d",
                                   StageClasses::kMaxLength, l));
  }
  const std::vector<int> lengths = StageLengths(m.steps(), l);
  const int stages = static_cast<int>(lengths.size());
  std::vector<int32_t> starts(request.start_states().begin(),
                              request.start_states().end());
  if (starts.empty()) starts.push_back(static_cast<int32_t>(m.start_state()));
  for (size_t i = 0; i < starts.size(); ++i) {
    if (absl::Status s = m.CheckStart(
            starts[i], absl::StrFormat("start_states[%d]", i).c_str());
        !s.ok()) {
      return ToGrpc(s);
    }
  }

  auto progress = [&](int k, int64_t admissible) {
    v1::ScapResponse event;
    v1::ScapStageProgress* p = event.mutable_progress();
    p->set_stage(k);
    p->set_stages(stages);
    p->set_admissible_sequences(admissible);
    p->set_elapsed_seconds(absl::ToDoubleSeconds(absl::Now() - start_time));
    writer->Write(event);
  };
  v1::ScapResponse final_event;
  v1::ScapResult* result = final_event.mutable_result();
  absl::StatusOr<ScapSolution> solution;
  switch (request.constraint_case()) {
    case v1::ScapRequest::kHard: {
      absl::StatusOr<std::vector<double>> limits =
          PerStage(request.hard().limits(), stages, "hard.limits", true);
      if (!limits.ok()) return ToGrpc(limits.status());
      if (request.hard().has_margin() && !(request.hard().margin() >= 0)) {
        return Invalid(absl::StrFormat("hard.margin must be >= 0, got %g",
                                       request.hard().margin()));
      }
      std::vector<std::shared_ptr<const AdmissibleSet>> sets;
      std::vector<const AdmissibleSet*> views;
      for (int k = stages - 1; k >= 0; --k) {
        if (context->IsCancelled()) {
          return grpc::Status(grpc::StatusCode::CANCELLED, "cancelled");
        }
        absl::StatusOr<std::shared_ptr<const AdmissibleSet>> set =
            Admissible(state, *estimator, m.num_actions(), lengths[k],
                       (*limits)[k], request.hard());
        if (!set.ok()) {
          return grpc::Status(
              static_cast<grpc::StatusCode>(set.status().code()),
              absl::StrFormat("hard.limits[%d]: %s", k,
                              set.status().message()));
        }
        progress(k, static_cast<int64_t>((*set)->size()));
        sets.push_back(*set);
      }
      std::reverse(sets.begin(), sets.end());
      for (const auto& s : sets) {
        views.push_back(s.get());
        result->add_admissible_sequences(static_cast<int64_t>(s->size()));
      }
      solution = ScapSolver::SolveHard(m, l, views);
      log.Add("constraint", "hard");
      break;
    }
    case v1::ScapRequest::kSoft: {
      absl::StatusOr<std::vector<double>> betas =
          PerStage(request.soft().betas(), stages, "soft.betas", false);
      if (!betas.ok()) return ToGrpc(betas.status());
      solution = ScapSolver::SolveSoft(m, l, estimator->table,
                                       estimator->bdm->config(), *betas);
      log.Add("constraint", "soft");
      break;
    }
    case v1::ScapRequest::CONSTRAINT_NOT_SET:
      return Invalid("constraint must be set: give hard or soft");
  }
  if (!solution.ok()) return ToGrpc(solution.status());
  for (int len : lengths) result->add_stage_lengths(len);
  if (request.include_values()) {
    for (int s = 0; s < m.num_states(); ++s) {
      result->add_values(solution->Value(0, s));
    }
  }
  for (int32_t start : starts) {
    v1::ScapPlan* plan = result->add_plans();
    plan->set_start_state(start);
    absl::StatusOr<ScapPlan> extracted =
        solution->Extract(m, *estimator->bdm, static_cast<StateId>(start));
    if (!extracted.ok()) {
      if (absl::IsFailedPrecondition(extracted.status())) continue;
      return ToGrpc(extracted.status());
    }
    plan->set_feasible(true);
    std::string digits;
    for (int a : extracted->actions) {
      plan->add_actions(a);
      plan->add_action_names(m.action_names()[a]);
      digits.push_back(static_cast<char>('0' + a));
    }
    if (m.num_actions() <= kMaxAlphabet) plan->set_digits(digits);
    for (StateId s : extracted->states) plan->add_states(s);
    if (automaton->grid.has_value()) {
      AppendCells(*automaton->grid, extracted->states, plan->mutable_cells());
    }
    plan->set_reward(extracted->reward);
    for (double c : extracted->stage_complexity) plan->add_stage_complexity(c);
    plan->set_objective(extracted->objective);
  }
  if (automaton->grid.has_value()) {
    *result->mutable_grid() = ToProto(*automaton->grid);
  }
  result->set_elapsed_seconds(absl::ToDoubleSeconds(absl::Now() - start_time));
  writer->Write(final_event);
  log.Add("stages", stages);
  log.Add("states", m.num_states());
  return grpc::Status::OK;
}

}  // namespace kplan::server
