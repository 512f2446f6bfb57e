// The catalogue of invalid planning requests: each gets a canonical status
// code and a message naming the field and the value, from a real server.
// docs/api.md lists the same cases.
#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_split.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "support/rooms.h"
#include "test_server.h"

namespace kplan {
namespace {

using ::testing::HasSubstr;

enum class Rpc { kSolve, kCops, kPlan, kScap };

struct Case {
  const char* name;
  Rpc rpc;
  // Mutates a valid request of the RPC's kind (all share one message here).
  std::function<void(v1::CopsRequest&, v1::PlanRequest&, v1::ScapRequest&)>
      mutate;
  grpc::StatusCode code;
  std::vector<std::string> fragments;
};

v1::InlineAutomaton Chain() {
  v1::InlineAutomaton m;
  m.set_num_states(3);
  m.add_action_names("stay");
  m.add_action_names("next");
  m.set_horizon(4);
  v1::NextLayer* next = m.add_next();
  v1::RewardLayer* reward = m.add_reward();
  for (int s = 0; s < 3; ++s) {
    next->add_states(s);
    next->add_states((s + 1) % 3);
    reward->add_values(0);
    reward->add_values(1);
  }
  return m;
}

// A name of 9006 bytes that, printed raw, would end a log line and turn a
// terminal red.
std::string HostileName() { return "\n\x1b[31m" + std::string(9000, 'x'); }

using C = v1::CopsRequest;
using P = v1::PlanRequest;
using S = v1::ScapRequest;
constexpr auto kInvalid = grpc::StatusCode::INVALID_ARGUMENT;

std::vector<Case> Catalogue() {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  return {
      {"no automaton",
       Rpc::kCops,
       [](C& c, P&, S&) { c.clear_automaton(); },
       kInvalid,
       {"automaton must be set"}},
      {"eval1 without size",
       Rpc::kCops,
       [](C& c, P&, S&) {
         c.mutable_automaton()->mutable_grid()->clear_size();
       },
       kInvalid,
       {"automaton.grid.size", "none"}},
      {"eval1 of size 1",
       Rpc::kCops,
       [](C& c, P&, S&) { c.mutable_automaton()->mutable_grid()->set_size(1); },
       kInvalid,
       {"automaton.grid.size must be >= 2", "got 1"}},
      {"grid without horizon whose start is its goal",
       Rpc::kCops,
       [](C& c, P&, S&) {
         auto* g = c.mutable_automaton()->mutable_grid();
         g->set_preset(v1::GRID_PRESET_UNSPECIFIED);
         g->add_goals()->set_x(1);
         g->mutable_goals(0)->set_y(1);
       },
       kInvalid,
       {"automaton.grid.start (1,1) is a goal", "automaton.grid.horizon"}},
      {"grid without preset, map or size (it was a silent 10 x 10)",
       Rpc::kCops,
       [](C& c, P&, S&) {
         auto* g = c.mutable_automaton()->mutable_grid();
         g->set_preset(v1::GRID_PRESET_UNSPECIFIED);
         g->clear_size();
         g->add_goals()->set_x(3);
         g->mutable_goals(0)->set_y(3);
       },
       kInvalid,
       {"automaton.grid.width and automaton.grid.height (or size, map or "
        "preset) are required without a preset, got none"}},
      {"grid without preset or map whose width is given alone",
       Rpc::kSolve,
       [](C& c, P&, S&) {
         auto* g = c.mutable_automaton()->mutable_grid();
         g->set_preset(v1::GRID_PRESET_UNSPECIFIED);
         g->clear_size();
         g->set_width(7);
         g->add_goals()->set_x(3);
         g->mutable_goals(0)->set_y(3);
       },
       kInvalid,
       {"automaton.grid.height (or size, map or preset) is required without "
        "a preset, got only automaton.grid.width = 7"}},
      {"goal outside the room",
       Rpc::kCops,
       [](C& c, P&, S&) {
         auto* goal = c.mutable_automaton()->mutable_grid()->add_goals();
         goal->set_x(6);
         goal->set_y(2);
       },
       kInvalid,
       {"automaton.grid.goals[0]", "(6,2)"}},
      {"start on an obstacle",
       Rpc::kCops,
       [](C& c, P&, S&) {
         auto* o = c.mutable_automaton()->mutable_grid()->add_obstacles();
         o->set_x(1);
         o->set_y(1);
       },
       kInvalid,
       {"automaton.grid.start", "obstacle"}},
      {"width 0",
       Rpc::kCops,
       [](C& c, P&, S&) {
         c.mutable_automaton()->mutable_grid()->set_width(0);
       },
       kInvalid,
       {"automaton.grid.width must be >= 1", "got 0"}},
      {"negative horizon",
       Rpc::kCops,
       [](C& c, P&, S&) {
         c.mutable_automaton()->mutable_grid()->set_horizon(-3);
       },
       kInvalid,
       {"automaton.grid.horizon must be >= 0", "got -3"}},
      {"grid too large for the server",
       Rpc::kSolve,
       [](C& c, P&, S&) {
         c.mutable_automaton()->mutable_grid()->set_size(100000);
       },
       kInvalid,
       {"automaton.grid", "max_automaton_size"}},
      {"grid of 4e12 cells (its |S| |A| (T + 1) overflowed 64 bits before "
       "the cap counted stored layers; found by fuzzing)",
       Rpc::kSolve,
       [](C& c, P&, S&) {
         c.mutable_automaton()->mutable_grid()->set_size(2000000);
       },
       kInvalid,
       {"automaton.grid", "4000000000000", "max_automaton_size"}},
      {"huge horizon: a stationary grid stores one layer, but its DP would "
       "not fit the memory cap",
       Rpc::kSolve,
       [](C& c, P&, S&) {
         c.mutable_automaton()->mutable_grid()->set_horizon(1000000000);
       },
       kInvalid,
       {"dynamic programming", "--max_memory_bytes"}},
      {"inline: no states",
       Rpc::kCops,
       [](C& c, P&, S&) {
         *c.mutable_automaton()->mutable_inline_() = Chain();
         c.mutable_automaton()->mutable_inline_()->set_num_states(0);
       },
       kInvalid,
       {"automaton.inline.num_states", "got 0"}},
      {"inline: no actions",
       Rpc::kCops,
       [](C& c, P&, S&) {
         *c.mutable_automaton()->mutable_inline_() = Chain();
         c.mutable_automaton()->mutable_inline_()->clear_action_names();
       },
       kInvalid,
       {"automaton.inline.action_names", "got 0"}},
      {"inline: duplicate action name",
       Rpc::kCops,
       [](C& c, P&, S&) {
         *c.mutable_automaton()->mutable_inline_() = Chain();
         c.mutable_automaton()->mutable_inline_()->set_action_names(1, "stay");
       },
       kInvalid,
       {"automaton.inline.action_names[1]", "stay"}},
      {"inline: next state out of range",
       Rpc::kCops,
       [](C& c, P&, S&) {
         *c.mutable_automaton()->mutable_inline_() = Chain();
         c.mutable_automaton()->mutable_inline_()->mutable_next(0)->set_states(
             3, 7);
       },
       kInvalid,
       {"automaton.inline.next[0][3]", "0..2", "got 7"}},
      {"inline: NaN reward",
       Rpc::kCops,
       [nan](C& c, P&, S&) {
         *c.mutable_automaton()->mutable_inline_() = Chain();
         c.mutable_automaton()
             ->mutable_inline_()
             ->mutable_reward(0)
             ->set_values(1, nan);
       },
       kInvalid,
       {"automaton.inline.reward[0][1]", "finite"}},
      {"inline: infinite reward",
       Rpc::kCops,
       [inf](C& c, P&, S&) {
         *c.mutable_automaton()->mutable_inline_() = Chain();
         c.mutable_automaton()
             ->mutable_inline_()
             ->mutable_reward(0)
             ->set_values(2, -inf);
       },
       kInvalid,
       {"automaton.inline.reward[0][2]", "finite"}},
      {"inline: rewards whose total overflows",
       Rpc::kCops,
       [](C& c, P&, S&) {
         *c.mutable_automaton()->mutable_inline_() = Chain();
         c.mutable_automaton()
             ->mutable_inline_()
             ->mutable_reward(0)
             ->set_values(1, 1e308);
       },
       kInvalid,
       {"automaton.inline.reward: the largest |reward|", "5 steps",
        "overflows"}},
      {"inline: wrong layer count",
       Rpc::kCops,
       [](C& c, P&, S&) {
         *c.mutable_automaton()->mutable_inline_() = Chain();
         auto* m = c.mutable_automaton()->mutable_inline_();
         *m->add_next() = m->next(0);
         *m->add_reward() = m->reward(0);
       },
       kInvalid,
       {"automaton.inline.next must have 1 or", "got 2"}},
      {"inline: short layer",
       Rpc::kCops,
       [](C& c, P&, S&) {
         *c.mutable_automaton()->mutable_inline_() = Chain();
         c.mutable_automaton()->mutable_inline_()->mutable_next(0)->add_states(
             0);
       },
       kInvalid,
       {"automaton.inline.next[0]", "6 entries", "got 7"}},
      {"inline: start state out of range",
       Rpc::kCops,
       [](C& c, P&, S&) {
         *c.mutable_automaton()->mutable_inline_() = Chain();
         c.mutable_automaton()->mutable_inline_()->set_start_state(5);
       },
       kInvalid,
       {"automaton.inline.start_state", "got 5"}},
      {"inline: action name over 64 bytes",
       Rpc::kCops,
       [](C& c, P&, S&) {
         *c.mutable_automaton()->mutable_inline_() = Chain();
         c.mutable_automaton()->mutable_inline_()->set_action_names(
             1, std::string(65, 'a'));
       },
       kInvalid,
       {"automaton.inline.action_names[1] must be at most 64 bytes long",
        "got 65 bytes"}},
      {"inline: action name of 9000 bytes with control characters",
       Rpc::kCops,
       [](C& c, P&, S&) {
         *c.mutable_automaton()->mutable_inline_() = Chain();
         c.mutable_automaton()->mutable_inline_()->set_action_names(
             0, HostileName());
       },
       kInvalid,
       {"automaton.inline.action_names[0]", "got 9006 bytes",
        "\"\\n\\x1b[31mxxx", "...\" (9006 bytes)"}},
      {"unknown grid action set",
       Rpc::kCops,
       [](C& c, P&, S&) {
         c.mutable_automaton()->mutable_grid()->set_actions(
             v1::GridActionSet(99));
       },
       kInvalid,
       {"automaton.grid.actions: unknown value 99", "GRID_ACTION_SET_FIVE"}},
      {"unknown grid preset",
       Rpc::kSolve,
       [](C& c, P&, S&) {
         c.mutable_automaton()->mutable_grid()->set_preset(v1::GridPreset(42));
       },
       kInvalid,
       {"automaton.grid.preset: unknown value 42"}},
      {"unknown table",
       Rpc::kCops,
       [](C& c, P&, S&) { c.mutable_estimator()->set_table("kplan-b7-d99"); },
       kInvalid,
       {"estimator.table", "kplan-b7-d99"}},
      {"table alphabet below the action count",
       Rpc::kCops,
       [](C& c, P&, S&) {
         c.mutable_automaton()->mutable_grid()->set_actions(
             v1::GRID_ACTION_SET_FIVE);
       },
       kInvalid,
       {"estimator.table syn-b4", "alphabet 4", "5 actions"}},
      {"table alphabet below the action count, Scap",
       Rpc::kScap,
       [](C& c, P&, S&) {
         c.mutable_automaton()->mutable_grid()->set_actions(
             v1::GRID_ACTION_SET_FIVE);
       },
       kInvalid,
       {"estimator.table syn-b4", "alphabet 4", "5 actions"}},
      {"table name of 9000 bytes with control characters",
       Rpc::kPlan,
       [](C& c, P&, S&) { c.mutable_estimator()->set_table(HostileName()); },
       kInvalid,
       {"estimator.table \"\\n\\x1b[31mxxx", "...\" (9006 bytes)",
        "is not loaded"}},
      {"unknown estimator kind",
       Rpc::kCops,
       [](C& c, P&, S&) {
         c.mutable_estimator()->set_kind(v1::EstimatorKind(9));
       },
       kInvalid,
       {"estimator.kind: unknown value 9", "ESTIMATOR_KIND_BDM"}},
      {"unknown partition",
       Rpc::kScap,
       [](C& c, P&, S&) {
         c.mutable_estimator()->set_partition(v1::Partition(5));
       },
       kInvalid,
       {"estimator.partition: unknown value 5"}},
      {"LZ76 for a search",
       Rpc::kCops,
       [](C& c, P&, S&) {
         c.mutable_estimator()->set_kind(v1::ESTIMATOR_KIND_LZ76);
       },
       kInvalid,
       {"estimator.kind", "LZ76"}},
      {"block above the table's max length",
       Rpc::kCops,
       [](C& c, P&, S&) { c.mutable_estimator()->set_block(9); },
       kInvalid,
       {"estimator.block", "1..8", "got 9"}},
      {"budget of 0 results",
       Rpc::kCops,
       [](C& c, P&, S&) { c.mutable_budget()->set_max_results(0); },
       kInvalid,
       {"budget.max_results must be > 0", "got 0"}},
      {"negative node budget",
       Rpc::kCops,
       [](C& c, P&, S&) { c.mutable_budget()->set_max_nodes(-5); },
       kInvalid,
       {"budget.max_nodes", "got -5"}},
      {"node budget above the server's cap",
       Rpc::kCops,
       [](C& c, P&, S&) {
         c.mutable_budget()->set_max_nodes(int64_t{1} << 40);
       },
       kInvalid,
       {"budget.max_nodes must be <= 1000000", "--max_nodes"}},
      {"memory budget of 0",
       Rpc::kCops,
       [](C& c, P&, S&) { c.mutable_budget()->set_max_memory_bytes(0); },
       kInvalid,
       {"budget.max_memory_bytes must be > 0"}},
      {"progress interval too short",
       Rpc::kCops,
       [](C& c, P&, S&) { c.set_progress_interval_ms(5); },
       kInvalid,
       {"progress_interval_ms must be >= 10", "got 5"}},
      {"start state out of range",
       Rpc::kCops,
       [](C& c, P&, S&) { c.set_start_state(999); },
       kInvalid,
       {"start_state", "0..24", "999"}},
      {"unknown COPS mode",
       Rpc::kCops,
       [](C& c, P&, S&) { c.set_mode(v1::CopsMode(7)); },
       kInvalid,
       {"mode: unknown value 7"}},
      {"negative beta",
       Rpc::kPlan,
       [](C&, P& p, S&) { p.set_beta(-1); },
       kInvalid,
       {"beta must be finite and >= 0", "got -1"}},
      {"NaN beta",
       Rpc::kPlan,
       [nan](C&, P& p, S&) { p.set_beta(nan); },
       kInvalid,
       {"beta must be finite and >= 0", "nan"}},
      {"SCAP without constraint",
       Rpc::kScap,
       [](C&, P&, S& s) { s.clear_hard(); },
       kInvalid,
       {"constraint must be set"}},
      {"SCAP limits of the wrong count",
       Rpc::kScap,
       [](C&, P&, S& s) {
         s.set_stage_length(4);  // two stages; three limits with the base
         s.mutable_hard()->add_limits(30);
         s.mutable_hard()->add_limits(30);
       },
       kInvalid,
       {"hard.limits must have 1 entry", "or 2", "got 3"}},
      {"SCAP negative limit",
       Rpc::kScap,
       [](C&, P&, S& s) { s.mutable_hard()->set_limits(0, -2); },
       kInvalid,
       {"hard.limits[0]", "got -2"}},
      {"SCAP NaN limit",
       Rpc::kScap,
       [nan](C&, P&, S& s) { s.mutable_hard()->set_limits(0, nan); },
       kInvalid,
       {"hard.limits[0]", "nan"}},
      {"SCAP infinite beta",
       Rpc::kScap,
       [inf](C&, P&, S& s) { s.mutable_soft()->add_betas(inf); },
       kInvalid,
       {"soft.betas[0] must be finite and >= 0", "inf"}},
      {"SCAP stage length 0",
       Rpc::kScap,
       [](C&, P&, S& s) { s.set_stage_length(0); },
       kInvalid,
       {"stage_length must be in 1..16", "got 0"}},
      {"SCAP start state out of range",
       Rpc::kScap,
       [](C&, P&, S& s) { s.add_start_states(25); },
       kInvalid,
       {"start_states[1]", "got 25"}},
      {"SCAP negative margin",
       Rpc::kScap,
       [](C&, P&, S& s) { s.mutable_hard()->set_margin(-1); },
       kInvalid,
       {"hard.margin must be", ">= 0", "got -1"}},
  };
}

class InvalidSpecTest : public ::testing::TestWithParam<size_t> {
 protected:
  static void SetUpTestSuite() {
    server_ = new testing::TestServer({"--max_nodes=1000000"});
  }
  static void TearDownTestSuite() { delete server_; }
  static testing::TestServer* server_;
};

testing::TestServer* InvalidSpecTest::server_ = nullptr;

// The server still answers after a refused request.
void ExpectHealthy(testing::TestServer& server) {
  grpc::ClientContext context;
  v1::GetServerInfoRequest request;
  v1::GetServerInfoResponse response;
  EXPECT_TRUE(server.stub().GetServerInfo(&context, request, &response).ok());
  EXPECT_EQ(response.tables_size(), 2);
}

template <typename Reader, typename Response>
grpc::Status Drain(Reader& reader, Response& event) {
  while (reader->Read(&event)) {
  }
  return reader->Finish();
}

TEST_P(InvalidSpecTest, RejectedWithCodeAndFieldNamed) {
  ASSERT_TRUE(server_->ok());
  const Case c = Catalogue()[GetParam()];
  SCOPED_TRACE(c.name);
  v1::CopsRequest cops;
  *cops.mutable_automaton() = testing::Room(5);
  cops.mutable_estimator()->set_table("syn-b4");
  cops.mutable_estimator()->set_block(8);
  v1::PlanRequest plan;
  v1::ScapRequest scap;
  scap.set_stage_length(8);
  scap.mutable_hard()->add_limits(40);
  scap.add_start_states(0);
  c.mutate(cops, plan, scap);
  // Plan and Scap share the Cops request's automaton and estimator.
  *plan.mutable_automaton() = cops.automaton();
  *plan.mutable_estimator() = cops.estimator();
  *scap.mutable_automaton() = cops.automaton();
  *scap.mutable_estimator() = cops.estimator();
  grpc::ClientContext context;
  grpc::Status status;
  switch (c.rpc) {
    case Rpc::kSolve: {
      v1::SolveOptimalRequest solve;
      *solve.mutable_automaton() = cops.automaton();
      v1::SolveOptimalResponse response;
      status = server_->stub().SolveOptimal(&context, solve, &response);
      break;
    }
    case Rpc::kCops: {
      auto reader = server_->stub().Cops(&context, cops);
      v1::CopsResponse event;
      status = Drain(reader, event);
      break;
    }
    case Rpc::kPlan: {
      auto reader = server_->stub().Plan(&context, plan);
      v1::PlanResponse event;
      status = Drain(reader, event);
      break;
    }
    case Rpc::kScap: {
      auto reader = server_->stub().Scap(&context, scap);
      v1::ScapResponse event;
      status = Drain(reader, event);
      break;
    }
  }
  EXPECT_EQ(status.error_code(), c.code) << status.error_message();
  for (const std::string& f : c.fragments) {
    EXPECT_THAT(status.error_message(), HasSubstr(f));
  }
  // Whatever the request held, the message is short and one line.
  EXPECT_LT(status.error_message().size(), 1024u);
  EXPECT_EQ(status.error_message().find('\n'), std::string::npos);
  ExpectHealthy(*server_);
}

INSTANTIATE_TEST_SUITE_P(Catalogue, InvalidSpecTest,
                         ::testing::Range<size_t>(0, Catalogue().size()),
                         [](const ::testing::TestParamInfo<size_t>& info) {
                           std::string name = Catalogue()[info.param].name;
                           for (char& ch : name) {
                             if (!std::isalnum(
                                     static_cast<unsigned char>(ch))) {
                               ch = '_';
                             }
                           }
                           return name;
                         });

// EstimateComplexity's bad input, and what a hostile name leaves in the log:
// escaped and bounded, never a raw newline or terminal escape.
TEST(UserStringTest, EstimateComplexityAndTheRequestLog) {
  testing::TestServer server;
  ASSERT_TRUE(server.ok());
  struct EstimateCase {
    const char* name;
    std::function<void(v1::EstimateComplexityRequest&)> mutate;
    std::vector<std::string> fragments;
  };
  const std::vector<EstimateCase> cases = {
      {"table name of 9000 bytes",
       [](v1::EstimateComplexityRequest& r) {
         r.mutable_estimator()->set_table(HostileName());
       },
       {"estimator.table \"\\n\\x1b[31mxxx", "...\" (9006 bytes)",
        "is not loaded", "syn-b2, syn-b4"}},
      {"control character in a sequence",
       [](v1::EstimateComplexityRequest& r) { r.set_sequences(0, "01\n1"); },
       {"sequences[0]: symbol '\\n' at position 2 is outside the alphabet "
        "0..1 of table syn-b2"}},
      {"unknown estimator kind",
       [](v1::EstimateComplexityRequest& r) {
         r.mutable_estimator()->set_kind(v1::EstimatorKind(-1));
       },
       {"estimator.kind: unknown value -1"}},
      {"unknown partition",
       [](v1::EstimateComplexityRequest& r) {
         r.mutable_estimator()->set_partition(v1::Partition(77));
       },
       {"estimator.partition: unknown value 77", "PARTITION_RECURSIVE (2)"}},
      {"LZ76 alphabet out of range",
       [](v1::EstimateComplexityRequest& r) {
         r.mutable_estimator()->set_kind(v1::ESTIMATOR_KIND_LZ76);
         r.mutable_estimator()->set_alphabet(12);
       },
       {"estimator.alphabet must be in 2..9, got 12"}},
  };
  for (const EstimateCase& c : cases) {
    SCOPED_TRACE(c.name);
    v1::EstimateComplexityRequest request;
    request.mutable_estimator()->set_table("syn-b2");
    request.add_sequences("0101");
    c.mutate(request);
    grpc::ClientContext context;
    v1::EstimateComplexityResponse response;
    grpc::Status status =
        server.stub().EstimateComplexity(&context, request, &response);
    EXPECT_EQ(status.error_code(), kInvalid) << status.error_message();
    for (const std::string& f : c.fragments) {
      EXPECT_THAT(status.error_message(), HasSubstr(f));
    }
    EXPECT_LT(status.error_message().size(), 1024u);
    ExpectHealthy(server);
  }
  // An action name too, through a streaming RPC.
  v1::CopsRequest cops;
  *cops.mutable_automaton()->mutable_inline_() = Chain();
  cops.mutable_automaton()->mutable_inline_()->set_action_names(0,
                                                                HostileName());
  cops.mutable_estimator()->set_table(HostileName());
  grpc::ClientContext context;
  auto reader = server.stub().Cops(&context, cops);
  v1::CopsResponse event;
  EXPECT_EQ(Drain(reader, event).error_code(), kInvalid);
  ExpectHealthy(server);

  // Every handler logs its line before answering, so the log is complete.
  const std::string log = server.process().Log();
  EXPECT_EQ(log.find('\x1b'), std::string::npos);
  EXPECT_EQ(log.find("xxxxxxxxxx\n"), std::string::npos);
  int estimate_lines = 0;
  for (absl::string_view line : absl::StrSplit(log, '\n')) {
    EXPECT_LT(line.size(), 4096u) << line.substr(0, 200);
    // No line starts with what followed the name's newline.
    EXPECT_FALSE(absl::StartsWith(line, "[31m")) << line.substr(0, 200);
    if (absl::StrContains(line, "method=EstimateComplexity") &&
        absl::StrContains(line, "table=\"\\n\\x1b[31mxxx")) {
      ++estimate_lines;
      EXPECT_THAT(line, HasSubstr("...\" (9006 bytes)"));
    }
  }
  EXPECT_EQ(estimate_lines, 1) << log.substr(0, 4000);
}

}  // namespace
}  // namespace kplan
