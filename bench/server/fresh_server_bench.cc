// A fresh kplan-server's first COPS call against its warm calls: each
// iteration starts a real kplan-server process (the built binary, default
// flags, the published alphabet-4 table when the shared data is there, else
// kplan's own), times its first eval1(n) call with k = 30 from the client,
// then three more calls on the same server. The benchmark's time is the
// first calls' mean; counters hold the medians over servers of the first
// call, of the best warm call and of their ratio, and the fastest of each.
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include "benchmark/benchmark.h"
#include "grpcpp/grpcpp.h"
#include "kplan/v1/planner.grpc.pb.h"
#include "support/server_process.h"
#include "support/test_tables.h"

namespace kplan {
namespace {

// The table flag and name: the published table if present, else kplan's.
std::pair<std::string, std::string> Table() {
  const std::string shared = testing::SharedDir();
  const std::string published = shared + "/ctm/ctm-b4-d12.tsv";
  std::error_code ec;
  if (!shared.empty() && std::filesystem::exists(published, ec)) {
    return {"--ctm_tables=" + published, "ctm-b4-d12"};
  }
  return {"--ctm_tables=", "kplan-b4-d12"};
}

v1::CopsRequest Eval1Cops(int n, bool exact, const std::string& table) {
  v1::CopsRequest request;
  v1::GridWorld* g = request.mutable_automaton()->mutable_grid();
  g->set_preset(v1::GRID_PRESET_EVAL1);
  g->set_size(n);
  g->set_actions(v1::GRID_ACTION_SET_FOUR);
  request.mutable_estimator()->set_table(table);
  request.mutable_budget()->set_max_results(30);
  if (exact) request.set_mode(v1::COPS_MODE_EXACT);
  return request;
}

// Seconds for one whole call (until the stream ends); nodes expanded out.
double TimedCall(v1::Planner::Stub& stub, const v1::CopsRequest& request,
                 int64_t* nodes) {
  const auto start = std::chrono::steady_clock::now();
  grpc::ClientContext context;
  auto reader = stub.Cops(&context, request);
  v1::CopsResponse event;
  while (reader->Read(&event)) {
    if (event.has_summary()) {
      *nodes = event.summary().progress().nodes_expanded();
    }
  }
  const grpc::Status status = reader->Finish();
  const std::chrono::duration<double> took =
      std::chrono::steady_clock::now() - start;
  return status.ok() ? took.count() : -1;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}

// Arg 0: room size; arg 1: 1 for the certified (exact) order.
void BM_FreshServerCops(benchmark::State& state) {
  const auto [table_flag, table] = Table();
  const auto request =
      Eval1Cops(static_cast<int>(state.range(0)), state.range(1) != 0, table);
  // Per server: its first call, its best warm call and their ratio. The
  // ratio is taken within one server, so that how fast one process happens
  // to run (its pages, a noisy neighbour) does not count as cold cost.
  std::vector<double> firsts, warms, ratios;
  int64_t nodes = 0;
  for (auto _ : state) {
    auto server = testing::ServerProcess::StartAsDeployed(
        KPLAN_SERVER_BINARY,
        {table_flag, "--metrics_port=-1", "--log_level=warn"});
    if (!server.ok()) {
      state.SkipWithError(std::string(server.status().message()).c_str());
      return;
    }
    auto channel = grpc::CreateChannel((*server)->address(),
                                       grpc::InsecureChannelCredentials());
    // Connected before the clock starts: the call is timed, not the
    // handshake.
    channel->WaitForConnected(std::chrono::system_clock::now() +
                              std::chrono::seconds(10));
    auto stub = v1::Planner::NewStub(channel);
    const double first = TimedCall(*stub, request, &nodes);
    double warm = 1e9;
    for (int i = 0; i < 3; ++i) {
      warm = std::min(warm, TimedCall(*stub, request, &nodes));
    }
    if (first < 0 || warm < 0) {
      state.SkipWithError("Cops failed");
      return;
    }
    state.SetIterationTime(first);
    firsts.push_back(first);
    warms.push_back(warm);
    ratios.push_back(first / warm);
  }
  const double warm_best = *std::min_element(warms.begin(), warms.end());
  state.counters["first_ms"] = Median(firsts) * 1e3;
  state.counters["first_min_ms"] =
      *std::min_element(firsts.begin(), firsts.end()) * 1e3;
  state.counters["warm_ms"] = Median(warms) * 1e3;
  state.counters["warm_min_ms"] = warm_best * 1e3;
  state.counters["first/warm"] = Median(ratios);
  state.counters["nodes"] = static_cast<double>(nodes);
  state.counters["warm_ns/node"] = warm_best * 1e9 / nodes;
}
BENCHMARK(BM_FreshServerCops)
    ->Args({60, 0})
    ->Args({60, 1})
    ->Iterations(5)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace kplan

BENCHMARK_MAIN();
