// SolveOptimal, Cops, Plan and Scap against a real kplan-server over
// loopback, through the generated stub.
#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <set>
#include <thread>

#include "absl/strings/str_cat.h"
#include "client/metrics_scrape.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "support/rooms.h"
#include "test_server.h"

namespace kplan {
namespace {

using ::testing::HasSubstr;
using testing::Room;

v1::Estimator Bdm(int block = 8) {
  v1::Estimator e;
  e.set_table("syn-b4");
  e.set_block(block);
  return e;
}

struct CopsRun {
  std::vector<v1::Solution> solutions;
  std::vector<v1::Progress> progress;
  v1::Summary summary;
  int summaries = 0;
  bool summary_last = false;
  grpc::Status status;
};

class PlanningRpcTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    server_ = new testing::TestServer(
        {"--max_nodes=50000000", "--max_concurrent_searches=4"});
  }
  static void TearDownTestSuite() { delete server_; }
  void SetUp() override { ASSERT_TRUE(server_->ok()); }

  CopsRun Cops(const v1::CopsRequest& request, int timeout_ms = 60000) {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() +
                         std::chrono::milliseconds(timeout_ms));
    auto reader = server_->stub().Cops(&context, request);
    CopsRun run;
    v1::CopsResponse event;
    while (reader->Read(&event)) {
      run.summary_last = false;
      if (event.has_solution()) run.solutions.push_back(event.solution());
      if (event.has_progress()) run.progress.push_back(event.progress());
      if (event.has_summary()) {
        run.summary = event.summary();
        ++run.summaries;
        run.summary_last = true;
      }
    }
    run.status = reader->Finish();
    return run;
  }

  double Complexity(const std::string& digits, const v1::Estimator& e) {
    v1::EstimateComplexityRequest request;
    *request.mutable_estimator() = e;
    request.add_sequences(digits);
    v1::EstimateComplexityResponse response;
    grpc::ClientContext context;
    EXPECT_TRUE(
        server_->stub().EstimateComplexity(&context, request, &response).ok());
    return response.results(0).value();
  }

  std::string Metrics() {
    return client::HttpGet("127.0.0.1", server_->process().metrics_port(),
                           "/metrics")
        .value_or("");
  }

  static testing::TestServer* server_;
};

testing::TestServer* PlanningRpcTest::server_ = nullptr;

// The paper's large room: C(118, 59) ~ 2.4e34 monotone paths, past what
// the exact count can hold; the log2 still gives it.
TEST_F(PlanningRpcTest, SolveOptimalCountsPastTwoToThe64) {
  v1::SolveOptimalRequest request;
  *request.mutable_automaton() = Room(60);
  v1::SolveOptimalResponse response;
  grpc::ClientContext context;
  ASSERT_TRUE(server_->stub().SolveOptimal(&context, request, &response).ok());
  EXPECT_EQ(response.optimal_sequences(), UINT64_MAX);
  const double log2_binomial =
      (std::lgamma(119.0) - 2 * std::lgamma(60.0)) / std::log(2.0);
  EXPECT_NEAR(response.optimal_sequences_log2(), log2_binomial, 1e-9);
}

TEST_F(PlanningRpcTest, SolveOptimalValuesAndCounts) {
  v1::SolveOptimalRequest request;
  *request.mutable_automaton() = Room(5);
  request.set_include_values(true);
  request.set_include_optimal_actions(true);
  v1::SolveOptimalResponse response;
  grpc::ClientContext context;
  ASSERT_TRUE(server_->stub().SolveOptimal(&context, request, &response).ok());
  EXPECT_EQ(response.value(), 1);
  EXPECT_EQ(response.start_state(), 0);
  EXPECT_EQ(response.optimal_sequences(), 70u);  // C(8, 4) monotone paths
  EXPECT_DOUBLE_EQ(response.optimal_sequences_log2(), std::log2(70.0));
  EXPECT_EQ(response.values_size(), 25);
  EXPECT_EQ(response.optimal_actions_size(), 8 * 25);
  // From (1,1) at t = 0 only right (0) and down (1) are optimal.
  EXPECT_EQ(response.optimal_actions(0), 0b0011u);
  EXPECT_EQ(response.grid().width(), 5);
  EXPECT_EQ(response.grid().goals(0).x(), 5);
}

TEST_F(PlanningRpcTest, CopsStreamsRankedOptimalSequencesThenSummary) {
  v1::CopsRequest request;
  *request.mutable_automaton() = Room(6);
  *request.mutable_estimator() = Bdm();
  request.mutable_budget()->set_max_results(12);
  CopsRun run = Cops(request);
  ASSERT_TRUE(run.status.ok()) << run.status.error_message();
  ASSERT_EQ(run.solutions.size(), 12u);
  EXPECT_EQ(run.summaries, 1);
  EXPECT_TRUE(run.summary_last);
  EXPECT_EQ(run.summary.stop_reason(), v1::STOP_REASON_FOUND_K);
  EXPECT_EQ(run.summary.optimal_reward(), 1);
  EXPECT_GT(run.summary.bytes_per_node(), 0);
  std::set<std::string> distinct;
  for (size_t i = 0; i < run.solutions.size(); ++i) {
    const v1::Solution& s = run.solutions[i];
    EXPECT_EQ(s.rank(), static_cast<int64_t>(i) + 1);
    ASSERT_EQ(s.actions_size(), 10);  // T = 2(6-1)-1 = 9
    EXPECT_EQ(s.states_size(), 11);
    EXPECT_EQ(s.cells_size(), 11);
    EXPECT_EQ(s.reward(), 1);
    EXPECT_EQ(s.cells(10).x(), 6);
    EXPECT_EQ(s.cells(10).y(), 6);
    // The reported complexity is the estimator's value of the sequence.
    EXPECT_NEAR(s.complexity(), Complexity(s.digits(), request.estimator()),
                1e-9);
    distinct.insert(s.digits());
  }
  EXPECT_EQ(distinct.size(), 12u);
}

TEST_F(PlanningRpcTest, CopsExactModeIsSortedByComplexity) {
  v1::CopsRequest request;
  *request.mutable_automaton() = Room(7);
  *request.mutable_estimator() = Bdm();
  request.set_mode(v1::COPS_MODE_EXACT);
  request.mutable_budget()->set_max_results(40);
  CopsRun run = Cops(request);
  ASSERT_TRUE(run.status.ok()) << run.status.error_message();
  ASSERT_EQ(run.solutions.size(), 40u);
  // The reference: every optimal sequence of the 7x7 room (6 moves right,
  // 0, and 6 down, 1: C(12, 6) = 924), scored by the server's plain BDM
  // estimator, not the search's incremental one.
  v1::EstimateComplexityRequest all;
  *all.mutable_estimator() = request.estimator();
  std::string digits = "000000111111";
  do {
    all.add_sequences(digits);
  } while (std::next_permutation(digits.begin(), digits.end()));
  ASSERT_EQ(all.sequences_size(), 924);
  v1::EstimateComplexityResponse scored;
  grpc::ClientContext context;
  ASSERT_TRUE(server_->stub().EstimateComplexity(&context, all, &scored).ok());
  std::map<std::string, double> reference;
  std::vector<double> least;
  for (int i = 0; i < all.sequences_size(); ++i) {
    reference[all.sequences(i)] = scored.results(i).value();
    least.push_back(scored.results(i).value());
  }
  std::sort(least.begin(), least.end());
  // Each solution is an optimal sequence with its own BDM, and the first 40
  // are the 40 least values of all (ties in any order).
  std::set<std::string> distinct;
  for (size_t i = 0; i < run.solutions.size(); ++i) {
    const v1::Solution& s = run.solutions[i];
    ASSERT_TRUE(reference.contains(s.digits())) << s.digits();
    EXPECT_NEAR(s.complexity(), reference[s.digits()], 1e-9) << s.digits();
    EXPECT_NEAR(s.complexity(), least[i], 1e-9) << "rank " << i + 1;
    distinct.insert(s.digits());
  }
  EXPECT_EQ(distinct.size(), 40u);
}

TEST_F(PlanningRpcTest, FirstSolutionArrivesBeforeTheSearchEnds) {
  // 705,432 optimal sequences in the 12x12 room: far more than one message
  // window; cancelling after the first solution must find the search alive.
  v1::CopsRequest request;
  *request.mutable_automaton() = Room(12);
  *request.mutable_estimator() = Bdm();
  request.set_mode(v1::COPS_MODE_EXACT);
  request.mutable_budget()->set_max_results(100000);
  grpc::ClientContext context;
  auto reader = server_->stub().Cops(&context, request);
  v1::CopsResponse event;
  bool got_solution = false;
  while (reader->Read(&event)) {
    ASSERT_FALSE(event.has_summary()) << "the search ended first";
    if (event.has_solution()) {
      got_solution = true;
      break;
    }
  }
  ASSERT_TRUE(got_solution);
  context.TryCancel();
  while (reader->Read(&event)) {
  }
  EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::CANCELLED);
}

TEST_F(PlanningRpcTest, DeadlineStopsTheSearch) {
  v1::CopsRequest request;
  *request.mutable_automaton() = Room(12);
  *request.mutable_estimator() = Bdm();
  request.set_mode(v1::COPS_MODE_EXACT);
  request.mutable_budget()->set_max_results(100000);
  CopsRun run = Cops(request, /*timeout_ms=*/300);
  EXPECT_EQ(run.status.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED);
  EXPECT_LT(run.solutions.size(), 100000u);
}

// The solutions a budget-stopped stream sent are whole, ranked results.
void ExpectIntactSolutions(const CopsRun& run, int actions) {
  std::set<std::string> distinct;
  for (size_t i = 0; i < run.solutions.size(); ++i) {
    const v1::Solution& s = run.solutions[i];
    EXPECT_EQ(s.rank(), static_cast<int64_t>(i) + 1);
    EXPECT_EQ(s.actions_size(), actions);
    EXPECT_EQ(s.digits().size(), static_cast<size_t>(actions));
    EXPECT_EQ(s.states_size(), actions + 1);
    EXPECT_EQ(s.reward(), run.summary.optimal_reward());
    distinct.insert(s.digits());
  }
  EXPECT_EQ(distinct.size(), run.solutions.size());
  EXPECT_EQ(run.summary.progress().solutions(),
            static_cast<int64_t>(run.solutions.size()));
}

// An anytime search that stops on its node budget has ended normally: the
// call is OK, the Summary names the budget, and the solutions stand.
TEST_F(PlanningRpcTest, NodeBudgetStopEndsOkAfterTheSolutions) {
  v1::CopsRequest request;
  *request.mutable_automaton() = Room(12);
  *request.mutable_estimator() = Bdm();
  request.mutable_budget()->set_max_results(100000);
  request.mutable_budget()->set_max_nodes(200000);
  request.set_progress_interval_ms(10);
  CopsRun run = Cops(request);
  ASSERT_TRUE(run.status.ok())
      << run.status.error_code() << " " << run.status.error_message();
  ASSERT_GE(run.solutions.size(), 1u);
  EXPECT_LT(run.solutions.size(), 100000u);
  EXPECT_EQ(run.summaries, 1);
  EXPECT_TRUE(run.summary_last);
  EXPECT_EQ(run.summary.stop_reason(), v1::STOP_REASON_NODE_LIMIT);
  EXPECT_GE(run.summary.progress().nodes_expanded(), 200000);
  EXPECT_LE(run.summary.progress().nodes_expanded(), 200000 + 1024);
  ExpectIntactSolutions(run, 22);  // T = 2(12-1)-1 = 21
}

TEST_F(PlanningRpcTest, MemoryBudgetStopEndsOkAfterTheSolutions) {
  constexpr int64_t kBudget = int64_t{16} << 20;
  v1::CopsRequest request;
  *request.mutable_automaton() = Room(12);
  *request.mutable_estimator() = Bdm();
  request.mutable_budget()->set_max_results(100000);
  request.mutable_budget()->set_max_memory_bytes(kBudget);
  request.set_progress_interval_ms(10);
  CopsRun run = Cops(request);
  ASSERT_TRUE(run.status.ok())
      << run.status.error_code() << " " << run.status.error_message();
  ASSERT_GE(run.solutions.size(), 1u);
  EXPECT_EQ(run.summaries, 1);
  EXPECT_TRUE(run.summary_last);
  EXPECT_EQ(run.summary.stop_reason(), v1::STOP_REASON_MEMORY_LIMIT);
  EXPECT_LE(run.summary.progress().memory_bytes(), kBudget);
  ExpectIntactSolutions(run, 22);
}

// Plan stops on its budget the same way.
TEST_F(PlanningRpcTest, PlanNodeBudgetStopEndsOk) {
  v1::PlanRequest request;
  *request.mutable_automaton() = Room(8);
  *request.mutable_estimator() = Bdm();
  request.set_beta(0.02);
  request.mutable_budget()->set_max_results(100000);
  request.mutable_budget()->set_max_nodes(20000);
  grpc::ClientContext context;
  auto reader = server_->stub().Plan(&context, request);
  v1::PlanResponse event;
  v1::Summary summary;
  int64_t solutions = 0;
  while (reader->Read(&event)) {
    if (event.has_solution()) ++solutions;
    if (event.has_summary()) summary = event.summary();
  }
  const grpc::Status status = reader->Finish();
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_EQ(summary.stop_reason(), v1::STOP_REASON_NODE_LIMIT);
  EXPECT_EQ(summary.progress().solutions(), solutions);
}

// The names come once, in the Summary, unless the request asks for them in
// every solution.
TEST_F(PlanningRpcTest, ActionNamesAreInTheSummaryOnceUnlessAsked) {
  v1::CopsRequest request;
  *request.mutable_automaton() = Room(6);
  *request.mutable_estimator() = Bdm();
  request.mutable_budget()->set_max_results(5);
  CopsRun plain = Cops(request);
  ASSERT_TRUE(plain.status.ok()) << plain.status.error_message();
  ASSERT_EQ(plain.solutions.size(), 5u);
  EXPECT_THAT(plain.summary.action_names(),
              ::testing::ElementsAre("right", "down", "left", "up"));
  for (const v1::Solution& s : plain.solutions) {
    EXPECT_EQ(s.action_names_size(), 0);
    EXPECT_EQ(s.actions_size(), 10);
  }

  request.set_include_action_names(true);
  CopsRun named = Cops(request);
  ASSERT_TRUE(named.status.ok()) << named.status.error_message();
  ASSERT_EQ(named.solutions.size(), 5u);
  EXPECT_THAT(named.summary.action_names(),
              ::testing::ElementsAre("right", "down", "left", "up"));
  for (const v1::Solution& s : named.solutions) {
    ASSERT_EQ(s.action_names_size(), s.actions_size());
    for (int t = 0; t < s.actions_size(); ++t) {
      EXPECT_EQ(s.action_names(t), named.summary.action_names(s.actions(t)));
    }
  }
  // Only the names differ.
  for (size_t i = 0; i < plain.solutions.size(); ++i) {
    EXPECT_EQ(plain.solutions[i].digits(), named.solutions[i].digits());
  }
}

TEST_F(PlanningRpcTest, PlanSendsActionNamesInTheSummary) {
  v1::PlanRequest request;
  *request.mutable_automaton() = Room(5);
  *request.mutable_estimator() = Bdm();
  request.set_beta(0.02);
  request.mutable_budget()->set_max_results(3);
  for (bool include : {false, true}) {
    request.set_include_action_names(include);
    grpc::ClientContext context;
    auto reader = server_->stub().Plan(&context, request);
    v1::PlanResponse event;
    std::vector<v1::Solution> found;
    v1::Summary summary;
    while (reader->Read(&event)) {
      if (event.has_solution()) found.push_back(event.solution());
      if (event.has_summary()) summary = event.summary();
    }
    ASSERT_TRUE(reader->Finish().ok());
    ASSERT_EQ(found.size(), 3u);
    EXPECT_EQ(summary.action_names_size(), 4);
    for (const v1::Solution& s : found) {
      EXPECT_EQ(s.action_names_size(), include ? s.actions_size() : 0);
    }
  }
}

TEST_F(PlanningRpcTest, PlanOrdersByObjective) {
  v1::PlanRequest request;
  *request.mutable_automaton() = Room(5);
  *request.mutable_estimator() = Bdm();
  request.set_beta(0.02);
  request.mutable_budget()->set_max_results(25);
  grpc::ClientContext context;
  auto reader = server_->stub().Plan(&context, request);
  v1::PlanResponse event;
  std::vector<v1::Solution> found;
  while (reader->Read(&event)) {
    if (event.has_solution()) found.push_back(event.solution());
  }
  ASSERT_TRUE(reader->Finish().ok());
  ASSERT_EQ(found.size(), 25u);
  for (size_t i = 0; i < found.size(); ++i) {
    EXPECT_NEAR(found[i].objective(),
                found[i].reward() - 0.02 * found[i].complexity(), 1e-9);
    if (i > 0) {
      EXPECT_GE(found[i - 1].objective(), found[i].objective() - 1e-9);
    }
  }
}

// Cops and SolveOptimal cache a DP with V_0 only; a Plan on the same
// automaton must get its own, with every V_t (else PlanSearch refuses it).
TEST_F(PlanningRpcTest, PlanAfterCopsAndSolveOptimalOnTheSameAutomaton) {
  v1::SolveOptimalRequest solve;
  *solve.mutable_automaton() = Room(7);
  v1::SolveOptimalResponse solved;
  {
    grpc::ClientContext context;
    ASSERT_TRUE(server_->stub().SolveOptimal(&context, solve, &solved).ok());
  }
  v1::CopsRequest cops;
  *cops.mutable_automaton() = Room(7);
  *cops.mutable_estimator() = Bdm();
  cops.mutable_budget()->set_max_results(3);
  CopsRun run = Cops(cops);
  ASSERT_TRUE(run.status.ok()) << run.status.error_message();
  EXPECT_EQ(run.solutions.size(), 3u);
  EXPECT_EQ(run.summary.optimal_reward(), solved.value());
  v1::PlanRequest plan;
  *plan.mutable_automaton() = Room(7);
  *plan.mutable_estimator() = Bdm();
  plan.set_beta(0.02);
  plan.mutable_budget()->set_max_results(3);
  grpc::ClientContext context;
  auto reader = server_->stub().Plan(&context, plan);
  v1::PlanResponse event;
  int found = 0;
  while (reader->Read(&event)) found += event.has_solution();
  const grpc::Status status = reader->Finish();
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_EQ(found, 3);
}

TEST_F(PlanningRpcTest, ScapWithoutLimitsEqualsDynamicProgramming) {
  // A 5-action room needs a table of >= 5 symbols: an inline 2-action
  // chain instead, with the alphabet-2 table.
  v1::ScapRequest request;
  v1::InlineAutomaton* m = request.mutable_automaton()->mutable_inline_();
  m->set_num_states(4);
  m->add_action_names("stay");
  m->add_action_names("next");
  m->set_horizon(11);
  v1::NextLayer* next = m->add_next();
  v1::RewardLayer* reward = m->add_reward();
  for (int s = 0; s < 4; ++s) {
    next->add_states(s);
    next->add_states((s + 1) % 4);
    reward->add_values(s == 3 ? 1 : 0);
    reward->add_values(0);
  }
  request.mutable_estimator()->set_table("syn-b2");
  request.mutable_estimator()->set_block(6);
  request.set_stage_length(6);
  request.mutable_hard()->add_limits(INFINITY);
  request.set_include_values(true);
  request.add_start_states(0);
  grpc::ClientContext context;
  auto reader = server_->stub().Scap(&context, request);
  v1::ScapResponse event;
  v1::ScapResult result;
  int progress = 0;
  while (reader->Read(&event)) {
    if (event.has_progress()) ++progress;
    if (event.has_result()) result = event.result();
  }
  ASSERT_TRUE(reader->Finish().ok());
  EXPECT_EQ(progress, 2);  // one per stage
  ASSERT_EQ(result.stage_lengths_size(), 2);
  EXPECT_EQ(result.admissible_sequences(0), 64);  // all of 2^6

  v1::SolveOptimalRequest dp;
  *dp.mutable_automaton() = request.automaton();
  dp.set_include_values(true);
  v1::SolveOptimalResponse optimal;
  grpc::ClientContext c2;
  ASSERT_TRUE(server_->stub().SolveOptimal(&c2, dp, &optimal).ok());
  ASSERT_EQ(result.values_size(), 4);
  for (int s = 0; s < 4; ++s) EXPECT_EQ(result.values(s), optimal.values(s));
  ASSERT_EQ(result.plans_size(), 1);
  EXPECT_TRUE(result.plans(0).feasible());
  EXPECT_EQ(result.plans(0).reward(), optimal.value());
  EXPECT_EQ(result.plans(0).actions_size(), 12);
  EXPECT_EQ(result.plans(0).stage_complexity_size(), 2);
}

TEST_F(PlanningRpcTest, ScapHardLimitsShrinkTheAdmissibleSets) {
  v1::ScapRequest request;
  v1::GridWorld* g = request.mutable_automaton()->mutable_grid();
  g->set_size(8);
  g->set_actions(v1::GRID_ACTION_SET_FOUR);
  g->add_goals()->set_x(8);
  g->mutable_goals(0)->set_y(8);
  g->set_horizon(15);
  *request.mutable_estimator() = Bdm();
  request.set_stage_length(8);
  request.add_start_states(0);
  request.mutable_hard()->add_limits(INFINITY);
  auto run = [&](const v1::ScapRequest& r, v1::ScapResult* result) {
    grpc::ClientContext context;
    auto reader = server_->stub().Scap(&context, r);
    v1::ScapResponse event;
    while (reader->Read(&event)) {
      if (event.has_result()) *result = event.result();
    }
    return reader->Finish();
  };
  v1::ScapResult all, tight;
  ASSERT_TRUE(run(request, &all).ok());
  EXPECT_EQ(all.admissible_sequences(0), 65536);  // 4^8
  // The least complex class of length 8: the constant sequences.
  request.mutable_hard()->set_limits(0, 0);
  grpc::Status zero = run(request, &tight);
  ASSERT_TRUE(zero.ok()) << zero.error_message();
  EXPECT_EQ(tight.admissible_sequences(0), 0);
  EXPECT_FALSE(tight.plans(0).feasible());
}

TEST_F(PlanningRpcTest, ConcurrentIdenticalScapComputeTheSetsOnce) {
  v1::ScapRequest request;
  v1::GridWorld* g = request.mutable_automaton()->mutable_grid();
  g->set_size(9);
  g->set_actions(v1::GRID_ACTION_SET_FOUR);
  g->add_goals()->set_x(5);
  g->mutable_goals(0)->set_y(5);
  g->set_horizon(15);
  *request.mutable_estimator() = Bdm(7);  // a key no other test uses
  request.set_stage_length(7);
  request.mutable_hard()->add_limits(30);
  const std::string before = Metrics();
  ASSERT_FALSE(before.empty()) << "no metrics endpoint";
  auto count = [](const std::string& m, const char* cache, const char* r) {
    // A series not yet incremented is not exported: it counts as 0.
    return client::FindSample(
               m, absl::StrCat("kplan_cache_requests_total{cache=\"", cache,
                               "\",result=\"", r, "\"}"))
        .value_or(0);
  };
  std::vector<std::thread> threads;
  std::atomic<int> ok{0};
  for (int i = 0; i < 2; ++i) {
    threads.emplace_back([&] {
      grpc::ClientContext context;
      auto reader = server_->stub().Scap(&context, request);
      v1::ScapResponse event;
      while (reader->Read(&event)) {
      }
      if (reader->Finish().ok()) ++ok;
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(ok, 2);
  const std::string after = Metrics();
  // Stages of 7, 7 and 2 actions: two distinct (length, limit) sets and two
  // class lists, each computed once whichever request asked first.
  EXPECT_EQ(count(after, "stage_classes", "miss") -
                count(before, "stage_classes", "miss"),
            2);
  EXPECT_EQ(count(after, "admissible_sets", "miss") -
                count(before, "admissible_sets", "miss"),
            2);
  EXPECT_GE(count(after, "admissible_sets", "hit") -
                count(before, "admissible_sets", "hit"),
            4);
}

// The server owns the numbering of cells: callers give start cells and
// read cells back, and never compute a state from a cell.
TEST_F(PlanningRpcTest, StartCellsAreMappedByTheServer) {
  v1::CopsRequest request;
  *request.mutable_automaton() = Room(4);
  *request.mutable_estimator() = Bdm();
  request.mutable_start_cell()->set_x(2);
  request.mutable_start_cell()->set_y(1);
  request.mutable_budget()->set_max_results(3);
  CopsRun run = Cops(request);
  ASSERT_TRUE(run.status.ok()) << run.status.error_message();
  ASSERT_FALSE(run.solutions.empty());
  EXPECT_EQ(run.summary.start_cell().x(), 2);
  EXPECT_EQ(run.summary.start_cell().y(), 1);
  for (const v1::Solution& s : run.solutions) {
    ASSERT_GT(s.cells_size(), 0);
    EXPECT_EQ(s.cells(0).x(), 2);
    EXPECT_EQ(s.cells(0).y(), 1);
    EXPECT_EQ(s.states(0), run.summary.start_state());
  }
  // One step nearer the goal than (1,1): 5 moves fill T + 1 = 6 steps, so
  // the first optimal sequence gets reward 2 (it waits on the goal).
  EXPECT_EQ(run.summary.optimal_reward(), 2);
}

TEST_F(PlanningRpcTest, StartCellErrorsNameTheFieldAndValue) {
  struct Case {
    std::function<void(v1::CopsRequest*)> edit;
    std::string message;
  };
  const std::vector<Case> cases = {
      {[](v1::CopsRequest* r) {
         r->set_start_state(0);
         r->mutable_start_cell()->set_x(1);
         r->mutable_start_cell()->set_y(1);
       },
       "give start_state or start_cell, not both"},
      {[](v1::CopsRequest* r) {
         r->mutable_start_cell()->set_x(5);
         r->mutable_start_cell()->set_y(1);
       },
       "start_cell must lie in the 4x4 room (1-based), got (5,1)"},
      {[](v1::CopsRequest* r) {
         r->mutable_start_cell()->set_x(0);
         r->mutable_start_cell()->set_y(-3);
       },
       "got (0,-3)"},
      {[](v1::CopsRequest* r) {
         v1::Cell* o = r->mutable_automaton()->mutable_grid()->add_obstacles();
         o->set_x(2);
         o->set_y(2);
         r->mutable_start_cell()->set_x(2);
         r->mutable_start_cell()->set_y(2);
       },
       "start_cell = (2,2) is an obstacle"},
      {[](v1::CopsRequest* r) {
         v1::InlineAutomaton* m = r->mutable_automaton()->mutable_inline_();
         m->set_num_states(1);
         m->add_action_names("a");
         m->set_horizon(0);
         m->add_next()->add_states(0);
         m->add_reward()->add_values(0);
         r->mutable_start_cell()->set_x(1);
         r->mutable_start_cell()->set_y(1);
       },
       "start_cell = (1,1) needs a grid world"},
  };
  for (const Case& c : cases) {
    v1::CopsRequest request;
    *request.mutable_automaton() = Room(4);
    *request.mutable_estimator() = Bdm();
    c.edit(&request);
    CopsRun run = Cops(request);
    EXPECT_EQ(run.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT)
        << c.message;
    EXPECT_THAT(run.status.error_message(), HasSubstr(c.message));
  }
}

TEST_F(PlanningRpcTest, ScapStartCellsGivePlansInOrderWithTheirCells) {
  v1::ScapRequest request;
  *request.mutable_automaton() = Room(4);
  *request.mutable_estimator() = Bdm(6);
  request.set_stage_length(6);
  request.mutable_hard()->add_limits(INFINITY);
  request.set_include_values(true);
  for (auto [x, y] : {std::pair{3, 1}, std::pair{1, 4}, std::pair{1, 1}}) {
    v1::Cell* c = request.add_start_cells();
    c->set_x(x);
    c->set_y(y);
  }
  grpc::ClientContext context;
  auto reader = server_->stub().Scap(&context, request);
  v1::ScapResponse event;
  v1::ScapResult result;
  while (reader->Read(&event)) {
    if (event.has_result()) result = event.result();
  }
  ASSERT_TRUE(reader->Finish().ok());
  ASSERT_EQ(result.plans_size(), 3);
  for (int i = 0; i < 3; ++i) {
    const v1::ScapPlan& plan = result.plans(i);
    EXPECT_EQ(plan.start_cell().x(), request.start_cells(i).x());
    EXPECT_EQ(plan.start_cell().y(), request.start_cells(i).y());
    ASSERT_GT(plan.cells_size(), 0);
    EXPECT_EQ(plan.cells(0).x(), plan.start_cell().x());
    EXPECT_EQ(plan.cells(0).y(), plan.start_cell().y());
    // state_cells maps the plan's start state back to its cell.
    ASSERT_LT(plan.start_state(), result.state_cells_size());
    EXPECT_EQ(result.state_cells(plan.start_state()).x(),
              plan.start_cell().x());
    EXPECT_EQ(result.state_cells(plan.start_state()).y(),
              plan.start_cell().y());
  }
  EXPECT_EQ(result.state_cells_size(), 16);
  EXPECT_EQ(result.values_size(), 16);

  request.add_start_states(0);
  grpc::ClientContext both;
  auto refused = server_->stub().Scap(&both, request);
  while (refused->Read(&event)) {
  }
  const grpc::Status status = refused->Finish();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(),
              HasSubstr("give start_states or start_cells, not both"));
}

TEST_F(PlanningRpcTest, SolveOptimalStateCellsCoverTheRoomOnce) {
  v1::SolveOptimalRequest request;
  *request.mutable_automaton() = Room(5);
  request.mutable_automaton()->mutable_grid()->set_width(3);
  request.mutable_automaton()->mutable_grid()->set_goal_position(
      v1::GRID_GOAL_POSITION_CORNER);
  request.mutable_start_cell()->set_x(3);
  request.mutable_start_cell()->set_y(2);
  request.set_include_values(true);
  v1::SolveOptimalResponse response;
  grpc::ClientContext context;
  const grpc::Status status =
      server_->stub().SolveOptimal(&context, request, &response);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_EQ(response.start_cell().x(), 3);
  EXPECT_EQ(response.start_cell().y(), 2);
  ASSERT_EQ(response.state_cells_size(), 15);
  std::set<std::pair<int, int>> seen;
  for (const v1::Cell& c : response.state_cells()) {
    EXPECT_GE(c.x(), 1);
    EXPECT_LE(c.x(), 3);
    EXPECT_GE(c.y(), 1);
    EXPECT_LE(c.y(), 5);
    seen.insert({c.x(), c.y()});
  }
  EXPECT_EQ(seen.size(), 15u);
  const v1::Cell& start = response.state_cells(response.start_state());
  EXPECT_EQ(start.x(), 3);
  EXPECT_EQ(start.y(), 2);
}

TEST_F(PlanningRpcTest, GoalPositionIsPlacedInTheRoomAsSized) {
  struct Case {
    v1::GridGoalPosition position;
    int width, height;
    v1::Cell goal;
  };
  auto cell = [](int x, int y) {
    v1::Cell c;
    c.set_x(x);
    c.set_y(y);
    return c;
  };
  for (const Case& c :
       {Case{v1::GRID_GOAL_POSITION_CORNER, 5, 3, cell(5, 3)},
        Case{v1::GRID_GOAL_POSITION_CENTER, 5, 3, cell(3, 2)},
        Case{v1::GRID_GOAL_POSITION_CENTER, 4, 6, cell(2, 3)}}) {
    v1::SolveOptimalRequest request;
    v1::GridWorld* grid = request.mutable_automaton()->mutable_grid();
    grid->set_width(c.width);
    grid->set_height(c.height);
    grid->set_horizon(8);
    grid->set_actions(v1::GRID_ACTION_SET_FOUR);
    grid->set_goal_position(c.position);
    v1::SolveOptimalResponse response;
    grpc::ClientContext context;
    ASSERT_TRUE(
        server_->stub().SolveOptimal(&context, request, &response).ok());
    ASSERT_EQ(response.grid().goals_size(), 1);
    EXPECT_EQ(response.grid().goals(0).x(), c.goal.x());
    EXPECT_EQ(response.grid().goals(0).y(), c.goal.y());
    EXPECT_EQ(response.grid().goal_position(),
              v1::GRID_GOAL_POSITION_UNSPECIFIED);
  }
  // A preset's room: EVAL2 is 60 x 60, the corner (60,60) and the centre
  // (30,30) without the caller knowing the size.
  v1::SolveOptimalRequest preset;
  v1::GridWorld* grid = preset.mutable_automaton()->mutable_grid();
  grid->set_preset(v1::GRID_PRESET_EVAL2_CORNER);
  grid->set_actions(v1::GRID_ACTION_SET_FOUR);
  grid->set_goal_position(v1::GRID_GOAL_POSITION_CENTER);
  v1::SolveOptimalResponse response;
  grpc::ClientContext context;
  ASSERT_TRUE(server_->stub().SolveOptimal(&context, preset, &response).ok());
  ASSERT_EQ(response.grid().goals_size(), 1);
  EXPECT_EQ(response.grid().goals(0).x(), 30);
  EXPECT_EQ(response.grid().goals(0).y(), 30);

  *grid->add_goals() = cell(2, 2);
  grpc::ClientContext both;
  const grpc::Status status =
      server_->stub().SolveOptimal(&both, preset, &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(),
              HasSubstr("give goals or goal_position, not both"));
}

// A value a newer client might send: refused by name, before any work.
TEST_F(PlanningRpcTest, UnknownGoalPositionIsRefused) {
  v1::SolveOptimalRequest request;
  *request.mutable_automaton() = Room(4);
  request.mutable_automaton()->mutable_grid()->set_goal_position(
      static_cast<v1::GridGoalPosition>(99));
  v1::SolveOptimalResponse response;
  grpc::ClientContext context;
  const grpc::Status status =
      server_->stub().SolveOptimal(&context, request, &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(),
              HasSubstr("automaton.grid.goal_position: unknown value 99"));
}

TEST_F(PlanningRpcTest, MetricsCountRequestsByMethodAndCode) {
  v1::SolveOptimalRequest request;
  *request.mutable_automaton() = Room(4);
  v1::SolveOptimalResponse response;
  grpc::ClientContext context;
  ASSERT_TRUE(server_->stub().SolveOptimal(&context, request, &response).ok());
  const std::string m = Metrics();
  EXPECT_GE(client::FindSample(
                m, "kplan_requests_total{code=\"OK\",method=\"SolveOptimal\"}")
                .value_or(-1),
            1);
  EXPECT_THAT(m, HasSubstr("kplan_request_duration_seconds_bucket"));
  EXPECT_THAT(m, HasSubstr("kplan_active_searches"));
}

}  // namespace
}  // namespace kplan
