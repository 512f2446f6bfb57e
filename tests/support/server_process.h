// ServerProcess: a real kplan-server child process on a free loopback port,
// for integration tests.
//
// Start() execs the binary with --host=127.0.0.1 --port=0 --metrics_port=0
// --arena_prefault_bytes=0 and the given flags (which win), then blocks until
// the server prints its "listening on" line (read from a pipe: no polling, no
// sleeps). The destructor stops it with SIGTERM. The server's log goes to a
// file whose contents Log() returns, for failure messages.
#ifndef KPLAN_TESTS_SUPPORT_SERVER_PROCESS_H_
#define KPLAN_TESTS_SUPPORT_SERVER_PROCESS_H_

#include <sys/types.h>

#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"

namespace kplan::testing {

class ServerProcess {
 public:
  static absl::StatusOr<std::unique_ptr<ServerProcess>> Start(
      const std::string& binary, const std::vector<std::string>& flags,
      absl::Duration startup_timeout = absl::Seconds(30));
  // Start() without the test-only --arena_prefault_bytes=0: the server's
  // own defaults, for benchmarks of what a deployed server does.
  static absl::StatusOr<std::unique_ptr<ServerProcess>> StartAsDeployed(
      const std::string& binary, const std::vector<std::string>& flags,
      absl::Duration startup_timeout = absl::Seconds(30));
  ~ServerProcess();

  ServerProcess(const ServerProcess&) = delete;
  ServerProcess& operator=(const ServerProcess&) = delete;

  // "127.0.0.1:PORT".
  const std::string& address() const { return address_; }
  int port() const { return port_; }
  // Port of the /metrics endpoint, 0 if the server has none.
  int metrics_port() const { return metrics_port_; }
  pid_t pid() const { return pid_; }

  // Sends `signal` and waits for the process; returns its exit status
  // (128 + signal if a signal killed it). Idempotent. In sanitizer builds a
  // sanitizer report in the server's log (or its exit status 66) adds a
  // test failure.
  int Stop(int signal);
  std::string Log() const;

 private:
  ServerProcess() = default;
  // Execs binary --host=127.0.0.1 --port=0 --metrics_port=0 then `flags`.
  static absl::StatusOr<std::unique_ptr<ServerProcess>> Exec(
      const std::string& binary, const std::vector<std::string>& flags,
      absl::Duration startup_timeout);

  pid_t pid_ = -1;
  int stdout_fd_ = -1;
  int port_ = 0;
  int metrics_port_ = 0;
  int exit_status_ = -1;
  std::string address_;
  std::string log_path_;
};

}  // namespace kplan::testing

#endif  // KPLAN_TESTS_SUPPORT_SERVER_PROCESS_H_
