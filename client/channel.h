// What every kplan subcommand shares: the channel to --server and the
// deadline of each call, both as the common flags say (CommonFlags, parsed
// by client/command_line.h and handed to each subcommand's body).
#ifndef KPLAN_CLIENT_CHANNEL_H_
#define KPLAN_CLIENT_CHANNEL_H_

#include <memory>

#include "client/command_line.h"
#include "grpcpp/grpcpp.h"

namespace kplan::client {

// A channel to `common.server`: plaintext, or TLS when a --tls_* flag is
// given (verifying the server with --tls_ca_file, presenting
// --tls_cert_file). A TLS file that cannot be read is bad usage: prints why
// and exits kExitUsage.
std::shared_ptr<grpc::Channel> MakeChannel(const CommonFlags& common);
// Sets the --timeout_ms deadline, from now, on `context`.
void SetDeadline(const CommonFlags& common, grpc::ClientContext& context);

}  // namespace kplan::client

#endif  // KPLAN_CLIENT_CHANNEL_H_
