// EstimateComplexity throughput over loopback: a PlannerService in this
// process behind a real gRPC server on 127.0.0.1, called through the
// generated stub.
#include <limits>
#include <random>
#include <thread>

#include "benchmark/benchmark.h"
#include "core/automaton/grid_world.h"
#include "core/budget/work_budget.h"
#include "core/complexity/ctm_table_io.h"
#include "core/complexity/ctm_table_set.h"
#include "core/planning/plan_search.h"
#include "grpcpp/grpcpp.h"
#include "kplan/v1/planner.grpc.pb.h"
#include "server/planner_service.h"
#include "server/server_state.h"
#include "spdlog/spdlog.h"
#include "support/test_tables.h"

namespace kplan {
namespace {

// The project's alphabet-4 table when it is built, else a synthetic one of
// the same shape; named "b4" either way.
std::shared_ptr<const CtmTable> Alphabet4Table() {
  auto loaded = LoadCtmTable(std::string(KPLAN_SOURCE_DIR) +
                             "/data/ctm/kplan-b4-d12.kctm");
  std::shared_ptr<const CtmTable> table =
      loaded.ok() ? std::make_shared<const CtmTable>(*std::move(loaded))
                  : testing::MakeTestTable(4, 12, 4);
  std::vector<std::vector<double>> values(table->max_length());
  for (int n = 1; n <= table->max_length(); ++n) {
    for (uint32_t i = 0; i < table->index().Size(n); ++i) {
      values[n - 1].push_back(table->Present(n, i)
                                  ? table->ValueAt(n, i)
                                  : std::numeric_limits<double>::quiet_NaN());
    }
  }
  auto renamed =
      CtmTable::FromValues("b4", 4, std::move(values), table->provenance());
  return std::make_shared<const CtmTable>(*std::move(renamed));
}

// kplan-server's defaults with fixed memory caps (16 GiB for the server, the
// most a derived per-search cap can be for a search), so that runs compare
// across machines and with earlier ones.
server::ServerLimits BenchLimits() {
  server::ServerLimits limits;
  limits.max_server_memory_bytes = server::kUnknownMemoryServerBytes;
  limits.max_memory_bytes = server::kMaxDerivedSearchMemoryBytes;
  return limits;
}

struct LoopbackServer {
  LoopbackServer() {
    spdlog::set_level(spdlog::level::warn);  // no per-request log lines
    auto table = testing::MakeTestTable(5, 12, 9);
    // The synthetic table is "test-b5".
    (void)tables.Add(table);
    (void)tables.Add(Alphabet4Table());
    service = std::make_unique<server::PlannerService>(
        &tables, BenchLimits(), server::CacheSizes(), &metrics);
    grpc::ServerBuilder builder;
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(),
                             &port);
    builder.RegisterService(service.get());
    grpc_server = builder.BuildAndStart();
    stub = v1::Planner::NewStub(
        grpc::CreateChannel("127.0.0.1:" + std::to_string(port),
                            grpc::InsecureChannelCredentials()));
  }
  CtmTableSet tables;
  server::Metrics metrics;  // counts, no exposer
  std::unique_ptr<server::PlannerService> service;
  std::unique_ptr<grpc::Server> grpc_server;
  std::unique_ptr<v1::Planner::Stub> stub;
  int port = 0;
};

LoopbackServer& Server() {
  static auto* server = new LoopbackServer();
  return *server;
}

v1::EstimateComplexityRequest Request(int batch) {
  v1::EstimateComplexityRequest request;
  request.mutable_estimator()->set_table("test-b5");
  std::mt19937 rng(1);
  std::uniform_int_distribution<int> d(0, 4);
  for (int i = 0; i < batch; ++i) {
    std::string s(120, '0');
    for (char& c : s) c = '0' + d(rng);
    request.add_sequences(s);
  }
  return request;
}

// Sequences per second for batches of `range(0)` 120-symbol sequences.
void BM_EstimateComplexityLoopback(benchmark::State& state) {
  auto& server = Server();
  const auto request = Request(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    grpc::ClientContext context;
    v1::EstimateComplexityResponse response;
    grpc::Status status =
        server.stub->EstimateComplexity(&context, request, &response);
    if (!status.ok()) state.SkipWithError(status.error_message().c_str());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_EstimateComplexityLoopback)
    ->Arg(1)
    ->Arg(100)
    ->Arg(1000)
    ->UseRealTime();

// Concurrent unary single-sequence requests from several client threads.
void BM_EstimateComplexityUnaryThreads(benchmark::State& state) {
  auto& server = Server();
  const auto request = Request(1);
  for (auto _ : state) {
    grpc::ClientContext context;
    v1::EstimateComplexityResponse response;
    grpc::Status status =
        server.stub->EstimateComplexity(&context, request, &response);
    if (!status.ok()) state.SkipWithError(status.error_message().c_str());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_EstimateComplexityUnaryThreads)->Threads(4)->UseRealTime();

v1::CopsRequest Eval1Cops(int n, int k) {
  v1::CopsRequest request;
  v1::GridWorld* g = request.mutable_automaton()->mutable_grid();
  g->set_preset(v1::GRID_PRESET_EVAL1);
  g->set_size(n);
  g->set_actions(v1::GRID_ACTION_SET_FOUR);
  request.mutable_estimator()->set_table("b4");
  request.mutable_budget()->set_max_results(k);
  return request;
}

// Time from sending a Cops request (paper's small room, 4 actions) to
// receiving its first solution.
void BM_CopsFirstSolutionLoopback(benchmark::State& state) {
  auto& server = Server();
  const auto request = Eval1Cops(10, 1);
  for (auto _ : state) {
    grpc::ClientContext context;
    auto reader = server.stub->Cops(&context, request);
    v1::CopsResponse event;
    while (reader->Read(&event) && !event.has_solution()) {
    }
    state.PauseTiming();
    while (reader->Read(&event)) {
    }
    reader->Finish();
    state.ResumeTiming();
  }
}
BENCHMARK(BM_CopsFirstSolutionLoopback)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// 30 sequences of eval1(n) through the server, and the same search in this
// process: their ratio is the cost of streaming.
void BM_CopsLoopback(benchmark::State& state) {
  auto& server = Server();
  const auto request = Eval1Cops(static_cast<int>(state.range(0)), 30);
  int64_t solutions = 0;
  int64_t nodes = 0;
  for (auto _ : state) {
    grpc::ClientContext context;
    auto reader = server.stub->Cops(&context, request);
    v1::CopsResponse event;
    while (reader->Read(&event)) {
      solutions += event.has_solution();
      if (event.has_summary()) {
        nodes += event.summary().progress().nodes_expanded();
      }
    }
    if (!reader->Finish().ok()) state.SkipWithError("Cops failed");
  }
  state.counters["solutions"] =
      benchmark::Counter(solutions, benchmark::Counter::kAvgIterations);
  state.counters["nodes"] =
      benchmark::Counter(nodes, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_CopsLoopback)
    ->Arg(10)
    ->Arg(60)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

int64_t RunCopsInProcess(const std::shared_ptr<const Automaton>& automaton,
                         const std::shared_ptr<const CtmTable>& table,
                         int64_t memory_budget) {
  SearchOptions options;
  options.max_results = 30;
  WorkBudget budget(WorkLimits{.max_memory_bytes = memory_budget});
  // The server's default pool, so both sides reuse warm search memory.
  static auto* pool = new std::shared_ptr<ChunkPool>(
      std::make_shared<ChunkPool>(server::CacheSizes().arena_pool_bytes));
  SearchCaches caches;
  caches.chunk_pool = *pool;
  auto search = PlanSearch::Create(automaton, table, options, caches, &budget);
  int64_t found = 0;
  search.value()->Run([&](const PlanResult&) { return ++found < 30; });
  benchmark::DoNotOptimize(found);
  return search.value()->stats().nodes_expanded;
}

// Arg 0: room size; arg 1: 1 to run each search on a fresh thread (as a
// server handler does), 0 on the benchmark's thread.
void BM_CopsInProcess(benchmark::State& state) {
  static auto table = Alphabet4Table();
  auto automaton = std::make_shared<const Automaton>(*MakeGridWorld(
      Eval1(static_cast<int>(state.range(0)), GridActions::kFour)));
  const int64_t budget = BenchLimits().max_memory_bytes;
  int64_t nodes = 0;
  for (auto _ : state) {
    if (state.range(1) != 0) {
      std::thread t(
          [&] { nodes += RunCopsInProcess(automaton, table, budget); });
      t.join();
    } else {
      nodes += RunCopsInProcess(automaton, table, budget);
    }
  }
  state.counters["nodes"] =
      benchmark::Counter(nodes, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_CopsInProcess)
    ->Args({10, 0})
    ->Args({60, 0})
    ->Args({60, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace kplan

BENCHMARK_MAIN();
