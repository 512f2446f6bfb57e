// What every kplan subcommand shares: the server flags, the channel, the
// deadline, and how an RPC error is reported.
#ifndef KPLAN_CLIENT_CHANNEL_H_
#define KPLAN_CLIENT_CHANNEL_H_

#include <memory>
#include <string>

#include "absl/flags/declare.h"
#include "grpcpp/grpcpp.h"

ABSL_DECLARE_FLAG(std::string, server);
ABSL_DECLARE_FLAG(int, timeout_ms);
ABSL_DECLARE_FLAG(std::string, tls_ca_file);
ABSL_DECLARE_FLAG(std::string, tls_cert_file);
ABSL_DECLARE_FLAG(std::string, tls_key_file);
ABSL_DECLARE_FLAG(std::string, tls_server_name);

namespace kplan::client {

// Exit codes: 0 success, 1 the server or the RPC failed, 2 bad usage.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitUsage = 2;

// A channel to --server: plaintext, or TLS when a --tls_* flag is given
// (verifying the server with --tls_ca_file, presenting --tls_cert_file).
// A TLS file that cannot be read is bad usage: prints why and exits
// kExitUsage.
std::shared_ptr<grpc::Channel> MakeChannel();
// Sets the --timeout_ms deadline on `context`.
void SetDeadline(grpc::ClientContext& context);
// Prints "kplan: <CODE>: <message>" to stderr; returns kExitFailure.
int ReportError(const grpc::Status& status);
// Prints "kplan: <message>" to stderr; returns kExitUsage.
int UsageError(const std::string& message);

}  // namespace kplan::client

#endif  // KPLAN_CLIENT_CHANNEL_H_
