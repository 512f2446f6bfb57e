// EstimateComplexity throughput over loopback: a PlannerService in this
// process behind a real gRPC server on 127.0.0.1, called through the
// generated stub.
#include <random>

#include "benchmark/benchmark.h"
#include "core/complexity/ctm_table_set.h"
#include "grpcpp/grpcpp.h"
#include "kplan/v1/planner.grpc.pb.h"
#include "server/planner_service.h"
#include "spdlog/spdlog.h"
#include "support/test_tables.h"

namespace kplan {
namespace {

struct LoopbackServer {
  LoopbackServer() {
    spdlog::set_level(spdlog::level::warn);  // no per-request log lines
    auto table = testing::MakeTestTable(5, 12, 9);
    // Rename through the set: the synthetic table is "test-b5".
    (void)tables.Add(table);
    service = std::make_unique<server::PlannerService>(
        &tables, server::ServerLimits(), server::CacheSizes(), &metrics);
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

}  // namespace
}  // namespace kplan

BENCHMARK_MAIN();
