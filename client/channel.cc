#include "client/channel.h"

#include <chrono>
#include <cstdlib>

#include "absl/flags/flag.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "client/command_line.h"
#include "core/util/pem_file.h"

ABSL_FLAG(std::string, server, "localhost:50051", "kplan-server address");
ABSL_FLAG(int, timeout_ms, 30000, "Deadline of each RPC, in milliseconds");
ABSL_FLAG(std::string, tls_ca_file, "",
          "PEM CA certificates to verify the server with; turns TLS on "
          "(any --tls_* flag does; without this one, the system's roots)");
ABSL_FLAG(std::string, tls_cert_file, "",
          "PEM client certificate chain, for servers that require one "
          "(mutual TLS); with --tls_key_file");
ABSL_FLAG(std::string, tls_key_file, "",
          "PEM private key of --tls_cert_file (unencrypted)");
ABSL_FLAG(std::string, tls_server_name, "",
          "Name to check the server's certificate against instead of the "
          "host of --server (e.g. when connecting by IP address)");

namespace kplan::client {
namespace {

absl::StatusOr<std::shared_ptr<grpc::Channel>> TryMakeChannel() {
  const std::string ca_file = absl::GetFlag(FLAGS_tls_ca_file);
  const std::string cert_file = absl::GetFlag(FLAGS_tls_cert_file);
  const std::string key_file = absl::GetFlag(FLAGS_tls_key_file);
  const std::string server_name = absl::GetFlag(FLAGS_tls_server_name);
  if (ca_file.empty() && cert_file.empty() && key_file.empty() &&
      server_name.empty()) {
    return grpc::CreateChannel(absl::GetFlag(FLAGS_server),
                               grpc::InsecureChannelCredentials());
  }
  if (cert_file.empty() != key_file.empty()) {
    return absl::InvalidArgumentError(
        "--tls_cert_file and --tls_key_file go together (both or neither)");
  }
  grpc::SslCredentialsOptions options;
  if (!ca_file.empty()) {
    absl::StatusOr<std::string> ca =
        ReadPemFile(ca_file, "CERTIFICATE", "--tls_ca_file");
    if (!ca.ok()) return ca.status();
    options.pem_root_certs = *std::move(ca);
  }
  if (!cert_file.empty()) {
    absl::StatusOr<std::string> cert =
        ReadPemFile(cert_file, "CERTIFICATE", "--tls_cert_file");
    if (!cert.ok()) return cert.status();
    absl::StatusOr<std::string> key =
        ReadPemFile(key_file, "PRIVATE KEY", "--tls_key_file");
    if (!key.ok()) return key.status();
    options.pem_cert_chain = *std::move(cert);
    options.pem_private_key = *std::move(key);
  }
  grpc::ChannelArguments args;
  if (!server_name.empty()) args.SetSslTargetNameOverride(server_name);
  return grpc::CreateCustomChannel(absl::GetFlag(FLAGS_server),
                                   grpc::SslCredentials(options), args);
}

}  // namespace

std::shared_ptr<grpc::Channel> MakeChannel() {
  absl::StatusOr<std::shared_ptr<grpc::Channel>> channel = TryMakeChannel();
  if (!channel.ok()) {
    UsageError(std::string(channel.status().message()));
    std::exit(kExitUsage);
  }
  return *std::move(channel);
}

absl::Status CheckChannelFlags() {
  if (absl::GetFlag(FLAGS_timeout_ms) < 1) {
    return FlagError("timeout_ms", ">= 1 (milliseconds)");
  }
  return absl::OkStatus();
}

void SetDeadline(grpc::ClientContext& context) {
  context.set_deadline(
      std::chrono::system_clock::now() +
      std::chrono::milliseconds(absl::GetFlag(FLAGS_timeout_ms)));
}

}  // namespace kplan::client
