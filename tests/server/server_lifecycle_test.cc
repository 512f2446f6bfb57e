// Start-up, health, reflection, a port already in use, and graceful
// shutdown of kplan-server.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/synchronization/notification.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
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
using ::testing::HasSubstr;
using ::testing::Not;

// Runs kplan-server in the foreground with `flags` (the process must exit
// by itself: `timeout` ends it after 60 s, exit 124); returns its exit
// status and its output.
std::pair<int, std::string> RunServerToExit(const std::string& flags) {
  static int counter = 0;
  const std::string log = absl::StrCat(::testing::TempDir(), "/kplan-exit-",
                                       ::getpid(), "-", counter++, ".log");
  const int status =
      std::system(absl::StrCat("timeout 60 ", KPLAN_SERVER_BINARY,
                               " --host=127.0.0.1 --metrics_port=-1 ", flags,
                               " >", log, " 2>&1")
                      .c_str());
  std::ifstream in(log);
  std::stringstream out;
  out << in.rdbuf();
  std::remove(log.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out.str()};
}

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

// Writes a small table in the published TSV format (the format
// tools/ctm/import_pybdm.py writes) to `path`: alphabet 4 from the name,
// lengths 1 and 2.
void WritePublishedTsv(const std::string& path) {
  std::ofstream out(path);
  out << "# ctm-b4-d12: CTM values (bits) of normalized strings, published\n"
      << "0\t3.5473880692782096\n"
      << "00\t5.4141012345247104\n"
      << "01\t5.4141040197301509\n";
}

// The shipped tables are named kplan-bN-dM and the published ones keep
// PyBDM's ctm-bN-dM: a published table loads beside the default tables as
// its file is named, and ListTables tells them apart by name and
// provenance.
TEST(ServerLifecycleTest, PublishedTableLoadsBesideTheDefaultTables) {
  const std::string dir =
      absl::StrCat(::testing::TempDir(), "/kplan-published-", ::getpid());
  std::filesystem::create_directories(dir);
  const std::string published = dir + "/ctm-b4-d12.tsv";
  WritePublishedTsv(published);
  // No --ctm_dir: the default folder next to the binary (data/ctm).
  auto started = testing::ServerProcess::Start(KPLAN_SERVER_BINARY,
                                               {"--ctm_tables=" + published});
  ASSERT_TRUE(started.ok()) << started.status();
  v1::ListTablesResponse tables;
  {
    grpc::ClientContext context;
    auto stub = v1::Planner::NewStub(grpc::CreateChannel(
        (*started)->address(), grpc::InsecureChannelCredentials()));
    ASSERT_TRUE(
        stub->ListTables(&context, v1::ListTablesRequest(), &tables).ok());
  }
  std::map<std::string, const v1::TableInfo*> by_name;
  for (const v1::TableInfo& t : tables.tables()) by_name[t.name()] = &t;
  ASSERT_TRUE(by_name.contains("kplan-b4-d12")) << tables.DebugString();
  ASSERT_TRUE(by_name.contains("ctm-b4-d12")) << tables.DebugString();
  EXPECT_EQ(by_name["kplan-b4-d12"]->provenance().method(), "sampled");
  EXPECT_EQ(by_name["kplan-b4-d12"]->alphabet(), 4);
  EXPECT_EQ(by_name["ctm-b4-d12"]->provenance().method(), "published");
  EXPECT_EQ(by_name["ctm-b4-d12"]->alphabet(), 4);
  EXPECT_EQ(by_name["ctm-b4-d12"]->rows(), 3u);
  // Every default table is the project's own.
  for (const auto& [name, info] : by_name) {
    if (name == "ctm-b4-d12") continue;
    EXPECT_TRUE(absl::StartsWith(name, "kplan-b")) << name;
    EXPECT_NE(info->provenance().method(), "published") << name;
  }
  EXPECT_EQ((*started)->Stop(SIGTERM), 0) << (*started)->Log();

  // A file that does take a default table's name fails start-up, and the
  // message names both files.
  const std::string clash = dir + "/kplan-b4-d12.tsv";
  WritePublishedTsv(clash);
  auto [code, out] = RunServerToExit("--port=0 --ctm_tables=" + clash);
  EXPECT_EQ(code, 1) << out;
  EXPECT_THAT(out, HasSubstr("\"kplan-b4-d12\" is already loaded from"));
  EXPECT_THAT(out, HasSubstr("data/ctm/kplan-b4-d12.kctm"));
  EXPECT_THAT(out, HasSubstr(clash));
  std::filesystem::remove_all(dir);
}

// Without tables the server would start and fail every BDM request; it
// refuses to start unless --allow_no_tables says tables are optional.
TEST(ServerLifecycleTest, NoTablesFailsStartupNamingTheFolder) {
  const std::string empty =
      absl::StrCat(::testing::TempDir(), "/kplan-empty-", ::getpid());
  std::filesystem::create_directories(empty);
  auto [code, out] =
      RunServerToExit(absl::StrCat("--port=0 --ctm_dir=", empty));
  EXPECT_EQ(code, 1) << out;
  EXPECT_THAT(out, HasSubstr(absl::StrCat("no CTM tables (--ctm_dir=", empty,
                                          " holds no *.kctm or *.tsv file)")));
  EXPECT_THAT(out, HasSubstr("--allow_no_tables"));
  auto [missing_code, missing_out] =
      RunServerToExit(absl::StrCat("--port=0 --ctm_dir=", empty, "/missing"));
  EXPECT_EQ(missing_code, 1) << missing_out;
  EXPECT_THAT(missing_out,
              HasSubstr(absl::StrCat("--ctm_dir=", empty, "/missing: ")));

  auto started = testing::ServerProcess::Start(
      KPLAN_SERVER_BINARY, {"--ctm_dir=" + empty, "--allow_no_tables"});
  ASSERT_TRUE(started.ok()) << started.status();
  {
    grpc::ClientContext context;
    v1::ListTablesResponse tables;
    auto stub = v1::Planner::NewStub(grpc::CreateChannel(
        (*started)->address(), grpc::InsecureChannelCredentials()));
    ASSERT_TRUE(
        stub->ListTables(&context, v1::ListTablesRequest(), &tables).ok());
    EXPECT_EQ(tables.tables_size(), 0);
  }
  EXPECT_EQ((*started)->Stop(SIGTERM), 0) << (*started)->Log();
  EXPECT_THAT((*started)->Log(), HasSubstr("no CTM tables loaded"));
  std::filesystem::remove_all(empty);
}

TEST(ServerLifecycleTest, BadDrainSecondsFailsStartup) {
  for (const std::string value : {"-1", "3601", "inf", "nan"}) {
    auto [code, out] =
        RunServerToExit(absl::StrCat("--port=0 --drain_seconds=", value));
    EXPECT_EQ(code, 2) << out;
    EXPECT_THAT(out, HasSubstr("--drain_seconds must be in [0, 3600]"));
  }
}

// gRPC would set SO_REUSEPORT, and a second server on the port would start
// and take part of the first one's connections.
TEST(ServerLifecycleTest, APortInUseIsAnError) {
  testing::TestServer first;
  ASSERT_TRUE(first.ok());
  const int port = first.process().port();
  auto [code, out] = RunServerToExit(
      absl::StrCat("--ctm_dir= --allow_no_tables --port=", port));
  EXPECT_EQ(code, 1) << out;
  EXPECT_THAT(out, HasSubstr(absl::StrCat("port ", port,
                                          " is in use (pass --reuse_port")));
  // The first server is unaffected.
  grpc::ClientContext context;
  v1::ListTablesResponse tables;
  EXPECT_TRUE(
      first.stub().ListTables(&context, v1::ListTablesRequest(), &tables).ok());
}

TEST(ServerLifecycleTest, ReusePortLetsTwoServersShareAPort) {
  testing::TestServer first({"--reuse_port"});
  ASSERT_TRUE(first.ok());
  const std::string port = absl::StrCat("--port=", first.process().port());
  auto second = testing::ServerProcess::Start(
      KPLAN_SERVER_BINARY,
      {port, "--reuse_port", "--ctm_dir=", "--allow_no_tables"});
  ASSERT_TRUE(second.ok()) << second.status();
  EXPECT_EQ((*second)->port(), first.process().port());
  EXPECT_EQ((*second)->Stop(SIGTERM), 0) << (*second)->Log();
}

// A search that would run for minutes is cancelled at the end of the
// drain, and the process exits (by itself or by its watchdog) within
// drain + 2 s of the signal.
TEST(ServerLifecycleTest, SigtermCancelsALongSearchAfterTheDrain) {
  constexpr double kDrainSeconds = 1;
  testing::TestServer server({"--drain_seconds=1", "--max_nodes=100000000000",
                              "--max_results=100000000"});
  ASSERT_TRUE(server.ok());
  v1::CopsRequest request;
  request.mutable_automaton()->mutable_grid()->set_preset(
      v1::GRID_PRESET_EVAL1);
  request.mutable_automaton()->mutable_grid()->set_size(60);
  request.mutable_automaton()->mutable_grid()->set_actions(
      v1::GRID_ACTION_SET_FOUR);
  request.mutable_estimator()->set_table("syn-b4");
  request.set_mode(v1::COPS_MODE_EXACT);
  request.mutable_budget()->set_max_results(100000000);
  request.mutable_budget()->set_max_nodes(100000000000);
  request.set_progress_interval_ms(10);

  grpc::ClientContext context;
  absl::Notification in_flight;
  grpc::Status status;
  int64_t events_after_signal = 0;
  // Atomic: absl::Notification's own ordering is invisible to
  // ThreadSanitizer (the system abseil is not instrumented).
  std::atomic<bool> got_progress{false};
  std::atomic<bool> signalled{false};
  std::thread reader([&] {
    auto stream = server.stub().Cops(&context, request);
    v1::CopsResponse event;
    while (stream->Read(&event)) {
      if (event.has_progress() && !got_progress) {
        got_progress = true;
        in_flight.Notify();
      }
      if (signalled) ++events_after_signal;
    }
    status = stream->Finish();
    if (!in_flight.HasBeenNotified()) in_flight.Notify();
  });
  in_flight.WaitForNotification();
  if (!got_progress) {
    reader.join();
    FAIL() << "the search did not start: " << status.error_message();
  }
  const absl::Time signal_time = absl::Now();
  signalled = true;
  const int exit_status = server.process().Stop(SIGTERM);
  const absl::Duration took = absl::Now() - signal_time;
  reader.join();
  std::printf(
      "SIGTERM: exit %d after %.0f ms (drain %.0f s); the stream got %lld "
      "events during the drain and ended %s\n",
      exit_status, absl::ToDoubleMilliseconds(took), kDrainSeconds,
      static_cast<long long>(events_after_signal),
      absl::StatusCodeToString(
          static_cast<absl::StatusCode>(status.error_code()))
          .c_str());
  // Drained (the search kept running), then cancelled, then exited.
  EXPECT_GT(events_after_signal, 0);
  EXPECT_FALSE(status.ok());
  EXPECT_NE(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED)
      << "the search ended on its own: " << status.error_message();
  EXPECT_GE(took, absl::Seconds(kDrainSeconds) - absl::Milliseconds(50));
  // The watchdog fires at drain + 2 s; the margin is the time it takes to
  // log, exit and be reaped.
  EXPECT_LE(took, absl::Seconds(kDrainSeconds + 2) + absl::Milliseconds(250))
      << server.process().Log();
  // The cancelled search returned: the server stopped cleanly (exit 0),
  // the watchdog did not have to end a running call.
  EXPECT_EQ(exit_status, 0) << server.process().Log();
  EXPECT_THAT(server.process().Log(),
              Not(HasSubstr("did not stop when cancelled")));
}

}  // namespace
}  // namespace kplan
