#include "client/channel.h"

#include <chrono>
#include <cstdlib>
#include <memory>
#include <string>
#include <utility>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "client/output.h"
#include "core/util/pem_file.h"

namespace kplan::client {
namespace {

absl::StatusOr<std::shared_ptr<grpc::Channel>> TryMakeChannel(
    const CommonFlags& common) {
  const std::string& ca_file = common.tls_ca_file;
  const std::string& cert_file = common.tls_cert_file;
  const std::string& key_file = common.tls_key_file;
  const std::string& server_name = common.tls_server_name;
  if (ca_file.empty() && cert_file.empty() && key_file.empty() &&
      server_name.empty()) {
    return grpc::CreateChannel(common.server,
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
  return grpc::CreateCustomChannel(common.server, grpc::SslCredentials(options),
                                   args);
}

}  // namespace

std::shared_ptr<grpc::Channel> MakeChannel(const CommonFlags& common) {
  absl::StatusOr<std::shared_ptr<grpc::Channel>> channel =
      TryMakeChannel(common);
  if (!channel.ok()) {
    UsageError(std::string(channel.status().message()));
    std::exit(kExitUsage);
  }
  return *std::move(channel);
}

void SetDeadline(const CommonFlags& common, grpc::ClientContext& context) {
  // The command line refuses --timeout_ms < 1 (CommandLine::AddCommonFlags).
  context.set_deadline(std::chrono::system_clock::now() +
                       std::chrono::milliseconds(common.timeout_ms));
}

}  // namespace kplan::client
