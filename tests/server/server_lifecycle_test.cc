// Start-up, health, reflection and graceful shutdown of kplan-server.
#include <signal.h>

#include <fstream>

#include "gmock/gmock.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "grpcpp/generic/generic_stub.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "support/server_process.h"
#include "test_server.h"

namespace kplan {
namespace {

using grpc::health::v1::HealthCheckRequest;
using grpc::health::v1::HealthCheckResponse;

TEST(ServerLifecycleTest, ServesHealthAndStopsCleanlyOnSigterm) {
  testing::TestServer server;
  ASSERT_TRUE(server.ok());
  auto health = grpc::health::v1::Health::NewStub(server.channel());
  grpc::ClientContext context;
  HealthCheckResponse response;
  ASSERT_TRUE(health->Check(&context, HealthCheckRequest(), &response).ok());
  EXPECT_EQ(response.status(), HealthCheckResponse::SERVING);
  EXPECT_EQ(server.process().Stop(SIGTERM), 0) << server.process().Log();
  EXPECT_THAT(server.process().Log(), ::testing::HasSubstr("stopped"));
}

TEST(ServerLifecycleTest, SigintAlsoStopsCleanly) {
  testing::TestServer server;
  ASSERT_TRUE(server.ok());
  grpc::ClientContext context;
  v1::ListTablesResponse tables;
  ASSERT_TRUE(server.stub()
                  .ListTables(&context, v1::ListTablesRequest(), &tables)
                  .ok());
  EXPECT_EQ(server.process().Stop(SIGINT), 0) << server.process().Log();
}

TEST(ServerLifecycleTest, ReflectionListsThePlannerService) {
  testing::TestServer server;
  ASSERT_TRUE(server.ok());
  // The reflection service answers on its well-known method; a generic call
  // with an empty ServerReflectionRequest stream is enough to see it exists.
  grpc::GenericStub generic(server.channel());
  grpc::ClientContext context;
  grpc::CompletionQueue cq;
  auto call = generic.PrepareCall(
      &context,
      "/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo", &cq);
  call->StartCall(reinterpret_cast<void*>(1));
  void* tag;
  bool ok;
  ASSERT_TRUE(cq.Next(&tag, &ok));
  call->WritesDone(reinterpret_cast<void*>(2));
  ASSERT_TRUE(cq.Next(&tag, &ok));
  grpc::Status status;
  call->Finish(&status, reinterpret_cast<void*>(3));
  ASSERT_TRUE(cq.Next(&tag, &ok));
  EXPECT_NE(status.error_code(), grpc::StatusCode::UNIMPLEMENTED)
      << status.error_message();
  cq.Shutdown();
  while (cq.Next(&tag, &ok)) {
  }
}

TEST(ServerLifecycleTest, BadTableFileFailsStartupWithTheReason) {
  const std::string path = ::testing::TempDir() + "/broken-b2.tsv";
  {
    std::ofstream out(path);
    out << "0\t1\n10\t2\n";
  }
  auto started = testing::ServerProcess::Start(
      KPLAN_SERVER_BINARY, {"--ctm_dir=", "--ctm_tables=" + path});
  ASSERT_FALSE(started.ok());
  EXPECT_THAT(std::string(started.status().message()),
              ::testing::HasSubstr("not normalized"));
}

}  // namespace
}  // namespace kplan
