// What every kplan subcommand shares: the server flags, the channel and
// the deadline.
#ifndef KPLAN_CLIENT_CHANNEL_H_
#define KPLAN_CLIENT_CHANNEL_H_

#include <memory>
#include <string>

#include "absl/flags/declare.h"
#include "absl/status/status.h"
#include "client/output.h"
#include "grpcpp/grpcpp.h"

ABSL_DECLARE_FLAG(std::string, server);
ABSL_DECLARE_FLAG(int, timeout_ms);
ABSL_DECLARE_FLAG(std::string, tls_ca_file);
ABSL_DECLARE_FLAG(std::string, tls_cert_file);
ABSL_DECLARE_FLAG(std::string, tls_key_file);
ABSL_DECLARE_FLAG(std::string, tls_server_name);

namespace kplan::client {

// OK iff --timeout_ms is >= 1; else the error naming the value given.
absl::Status CheckChannelFlags();
// A channel to --server: plaintext, or TLS when a --tls_* flag is given
// (verifying the server with --tls_ca_file, presenting --tls_cert_file).
// A TLS file that cannot be read is bad usage: prints why and exits
// kExitUsage.
std::shared_ptr<grpc::Channel> MakeChannel();
// Sets the --timeout_ms deadline on `context`.
void SetDeadline(grpc::ClientContext& context);

}  // namespace kplan::client

#endif  // KPLAN_CLIENT_CHANNEL_H_
