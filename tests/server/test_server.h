// A kplan-server for a test suite: synthetic CTM tables written to a fresh
// directory, the real binary started on a loopback port, and a stub.
#ifndef KPLAN_TESTS_SERVER_TEST_SERVER_H_
#define KPLAN_TESTS_SERVER_TEST_SERVER_H_

#include <stdlib.h>
#include <unistd.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/complexity/ctm_table_io.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "kplan/v1/planner.grpc.pb.h"
#include "support/server_process.h"
#include "support/test_tables.h"

namespace kplan::testing {

class TestServer {
 public:
  // Tables "syn-b2" (alphabet 2, lengths 1..10) and "syn-b4" (alphabet 4,
  // lengths 1..8, every 9th string absent).
  explicit TestServer(std::vector<std::string> flags = {}) {
    // An idle client channel answers the server's shutdown handshake only
    // when gRPC's backup poller runs (every 5 s by default); tests stop
    // servers while holding channels, so poll often.
    setenv("GRPC_CLIENT_CHANNEL_BACKUP_POLL_INTERVAL_MS", "50", 0);
    static int counter = 0;
    dir_ = std::filesystem::temp_directory_path() /
           ("kplan-test-tables-" + std::to_string(::getpid()) + "-" +
            std::to_string(counter++));
    std::filesystem::create_directories(dir_);
    b2_ = Rename(MakeTestTable(2, 10, 21), "syn-b2");
    b4_ = Rename(MakeTestTable(4, 8, 22, 9), "syn-b4");
    flags.push_back("--ctm_dir=" + dir_.string());
    auto started = ServerProcess::Start(KPLAN_SERVER_BINARY, flags);
    if (!started.ok()) {
      ADD_FAILURE() << started.status();
      return;
    }
    process_ = *std::move(started);
    channel_ = grpc::CreateChannel(process_->address(),
                                   grpc::InsecureChannelCredentials());
    stub_ = v1::Planner::NewStub(channel_);
  }
  ~TestServer() {
    stub_.reset();
    channel_.reset();
    process_.reset();
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }

  bool ok() const { return process_ != nullptr; }
  ServerProcess& process() { return *process_; }
  v1::Planner::Stub& stub() { return *stub_; }
  std::shared_ptr<grpc::Channel> channel() { return channel_; }
  // The same tables, in process, as the server loaded them.
  std::shared_ptr<const CtmTable> b2() const { return b2_; }
  std::shared_ptr<const CtmTable> b4() const { return b4_; }

 private:
  std::shared_ptr<const CtmTable> Rename(std::shared_ptr<const CtmTable> t,
                                         const std::string& name) {
    const std::string path = (dir_ / (name + ".kctm")).string();
    EXPECT_TRUE(WriteCtmTable(*t, path).ok());
    auto loaded = LoadCtmTable(path);
    EXPECT_TRUE(loaded.ok()) << loaded.status();
    return std::make_shared<const CtmTable>(*std::move(loaded));
  }

  std::filesystem::path dir_;
  std::shared_ptr<const CtmTable> b2_, b4_;
  std::unique_ptr<ServerProcess> process_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::Planner::Stub> stub_;
};

}  // namespace kplan::testing

#endif  // KPLAN_TESTS_SERVER_TEST_SERVER_H_
