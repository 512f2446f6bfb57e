// kplan-server over TLS and mutual TLS, with certificates made by the
// openssl command at test time: who gets answers, who is refused, and the
// kplan CLI's TLS flags. Skipped when openssl is not on PATH.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "kplan/v1/planner.grpc.pb.h"
#include "support/server_process.h"

namespace kplan {
namespace {

using grpc::health::v1::HealthCheckRequest;
using grpc::health::v1::HealthCheckResponse;
using ::testing::HasSubstr;

std::string Slurp(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Result {
  int exit_code;
  std::string out;  // stdout and stderr
};

Result Shell(const std::string& command, const std::filesystem::path& log) {
  const int status =
      std::system(absl::StrCat(command, " >", log.string(), " 2>&1").c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, Slurp(log)};
}

// A CA, a server certificate it signed (SAN localhost and 127.0.0.1), a
// client certificate it signed, and a second CA that signed nothing here.
class Pki {
 public:
  static std::unique_ptr<Pki> Make(std::string* error) {
    auto pki = std::unique_ptr<Pki>(new Pki());
    pki->dir_ = std::filesystem::temp_directory_path() /
                absl::StrCat("kplan-tls-test-", ::getpid());
    std::filesystem::create_directories(pki->dir_);
    std::ofstream(pki->Path("server.ext"))
        << "subjectAltName=DNS:localhost,IP:127.0.0.1\n"
           "extendedKeyUsage=serverAuth\n";
    std::ofstream(pki->Path("client.ext")) << "extendedKeyUsage=clientAuth\n";
    const std::string key = "-newkey ec -pkeyopt ec_paramgen_curve:prime256v1";
    const std::vector<std::string> steps = {
        // The CAs.
        absl::StrCat("openssl req -x509 ", key,
                     " -nodes -sha256 -days 2 -subj '/CN=kplan test CA' "
                     "-addext basicConstraints=critical,CA:TRUE "
                     "-addext keyUsage=critical,keyCertSign,cRLSign "
                     "-keyout ca.key -out ca.crt"),
        absl::StrCat("openssl req -x509 ", key,
                     " -nodes -sha256 -days 2 -subj '/CN=another CA' "
                     "-addext basicConstraints=critical,CA:TRUE "
                     "-addext keyUsage=critical,keyCertSign,cRLSign "
                     "-keyout other-ca.key -out other-ca.crt"),
        // The server's and the client's certificates.
        absl::StrCat("openssl req ", key,
                     " -nodes -subj '/CN=localhost' -keyout server.key "
                     "-out server.csr"),
        "openssl x509 -req -sha256 -days 2 -in server.csr -CA ca.crt "
        "-CAkey ca.key -CAcreateserial -extfile server.ext -out server.crt",
        absl::StrCat("openssl req ", key,
                     " -nodes -subj '/CN=kplan test client' "
                     "-keyout client.key -out client.csr"),
        "openssl x509 -req -sha256 -days 2 -in client.csr -CA ca.crt "
        "-CAkey ca.key -CAcreateserial -extfile client.ext -out client.crt",
    };
    for (const std::string& step : steps) {
      Result r = Shell(absl::StrCat("cd '", pki->dir_.string(), "' && ", step),
                       pki->Path("openssl.log"));
      if (r.exit_code != 0) {
        *error = absl::StrCat(step, " failed:\n", r.out);
        return nullptr;
      }
    }
    return pki;
  }
  ~Pki() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }

  std::string Path(const std::string& name) const {
    return (dir_ / name).string();
  }
  std::string Pem(const std::string& name) const { return Slurp(Path(name)); }

  // Server flags for TLS, and for mutual TLS with this CA.
  std::vector<std::string> TlsFlags() const {
    return {"--ctm_dir=", "--allow_no_tables", "--drain_seconds=1",
            "--tls_cert_file=" + Path("server.crt"),
            "--tls_key_file=" + Path("server.key")};
  }
  std::vector<std::string> MutualTlsFlags() const {
    std::vector<std::string> flags = TlsFlags();
    flags.push_back("--tls_client_ca_file=" + Path("ca.crt"));
    return flags;
  }

 private:
  Pki() = default;
  std::filesystem::path dir_;
};

class TlsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // See tests/server/test_server.h: stopping a server while holding
    // channels needs the backup poller to run often.
    setenv("GRPC_CLIENT_CHANNEL_BACKUP_POLL_INTERVAL_MS", "50", 0);
    if (std::system("command -v openssl >/dev/null 2>&1") != 0) return;
    pki_ = Pki::Make(&pki_error_).release();
  }
  static void TearDownTestSuite() {
    delete pki_;
    pki_ = nullptr;
  }
  void SetUp() override {
    if (pki_ == nullptr && pki_error_.empty()) {
      GTEST_SKIP() << "openssl is not on PATH (tools/install-deps.sh "
                      "installs it); the TLS tests need it to make "
                      "certificates";
    }
    ASSERT_NE(pki_, nullptr) << pki_error_;
  }

  std::unique_ptr<testing::ServerProcess> Start(
      const std::vector<std::string>& flags) {
    auto started = testing::ServerProcess::Start(KPLAN_SERVER_BINARY, flags);
    EXPECT_TRUE(started.ok()) << started.status();
    return started.ok() ? *std::move(started) : nullptr;
  }

  // A TLS channel trusting `ca` (a file of the Pki), with the client
  // certificate when `client_cert`.
  static std::shared_ptr<grpc::Channel> TlsChannel(const std::string& target,
                                                   const std::string& ca,
                                                   bool client_cert = false) {
    grpc::SslCredentialsOptions options;
    options.pem_root_certs = pki_->Pem(ca);
    if (client_cert) {
      options.pem_cert_chain = pki_->Pem("client.crt");
      options.pem_private_key = pki_->Pem("client.key");
    }
    return grpc::CreateChannel(target, grpc::SslCredentials(options));
  }

  static grpc::Status ServerInfo(const std::shared_ptr<grpc::Channel>& channel,
                                 v1::GetServerInfoResponse* response) {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() +
                         std::chrono::seconds(10));
    return v1::Planner::NewStub(channel)->GetServerInfo(
        &context, v1::GetServerInfoRequest(), response);
  }

  static grpc::Status Health(const std::shared_ptr<grpc::Channel>& channel,
                             HealthCheckResponse* response) {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() +
                         std::chrono::seconds(10));
    return grpc::health::v1::Health::NewStub(channel)->Check(
        &context, HealthCheckRequest(), response);
  }

  // The kplan CLI with `args`.
  static Result Cli(const std::string& args) {
    return Shell(absl::StrCat(KPLAN_CLI_BINARY, " ", args),
                 pki_->Path("cli.log"));
  }

  static Pki* pki_;
  static std::string pki_error_;
};

Pki* TlsTest::pki_ = nullptr;
std::string TlsTest::pki_error_;

TEST_F(TlsTest, ClientTrustingTheCaGetsAnswers) {
  auto server = Start(pki_->TlsFlags());
  ASSERT_NE(server, nullptr);
  for (const std::string& target :
       {server->address(), absl::StrCat("localhost:", server->port())}) {
    SCOPED_TRACE(target);
    auto channel = TlsChannel(target, "ca.crt");
    v1::GetServerInfoResponse info;
    grpc::Status status = ServerInfo(channel, &info);
    EXPECT_TRUE(status.ok()) << status.error_message() << "\n" << server->Log();
    HealthCheckResponse health;
    status = Health(channel, &health);
    ASSERT_TRUE(status.ok()) << status.error_message();
    EXPECT_EQ(health.status(), HealthCheckResponse::SERVING);
  }
  EXPECT_THAT(server->Log(), HasSubstr("(TLS)"));
  EXPECT_EQ(server->Stop(SIGTERM), 0) << server->Log();
}

TEST_F(TlsTest, PlaintextClientIsRefused) {
  auto server = Start(pki_->TlsFlags());
  ASSERT_NE(server, nullptr);
  v1::GetServerInfoResponse info;
  grpc::Status status =
      ServerInfo(grpc::CreateChannel(server->address(),
                                     grpc::InsecureChannelCredentials()),
                 &info);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::UNAVAILABLE)
      << status.error_message();
}

TEST_F(TlsTest, ClientTrustingAnotherCaIsRefused) {
  auto server = Start(pki_->TlsFlags());
  ASSERT_NE(server, nullptr);
  v1::GetServerInfoResponse info;
  grpc::Status status =
      ServerInfo(TlsChannel(server->address(), "other-ca.crt"), &info);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::UNAVAILABLE)
      << status.error_message();
}

TEST_F(TlsTest, ANameTheCertificateDoesNotHoldIsRefused) {
  auto server = Start(pki_->TlsFlags());
  ASSERT_NE(server, nullptr);
  grpc::SslCredentialsOptions options;
  options.pem_root_certs = pki_->Pem("ca.crt");
  grpc::ChannelArguments args;
  args.SetSslTargetNameOverride("kplan.example.org");
  v1::GetServerInfoResponse info;
  grpc::Status status =
      ServerInfo(grpc::CreateCustomChannel(server->address(),
                                           grpc::SslCredentials(options), args),
                 &info);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::UNAVAILABLE)
      << status.error_message();
}

TEST_F(TlsTest, MutualTlsNeedsAClientCertificateFromTheCa) {
  auto server = Start(pki_->MutualTlsFlags());
  ASSERT_NE(server, nullptr);
  v1::GetServerInfoResponse info;
  grpc::Status without =
      ServerInfo(TlsChannel(server->address(), "ca.crt"), &info);
  EXPECT_EQ(without.error_code(), grpc::StatusCode::UNAVAILABLE)
      << without.error_message();
  grpc::Status with = ServerInfo(
      TlsChannel(server->address(), "ca.crt", /*client_cert=*/true), &info);
  EXPECT_TRUE(with.ok()) << with.error_message() << "\n" << server->Log();
  EXPECT_THAT(server->Log(), HasSubstr("(mutual TLS)"));
}

TEST_F(TlsTest, CliHealthOverTls) {
  auto server = Start(pki_->TlsFlags());
  ASSERT_NE(server, nullptr);
  const std::string ca = "--tls_ca_file=" + pki_->Path("ca.crt");
  Result r = Cli(absl::StrCat("--server=", server->address(), " ", ca,
                              " --timeout_ms=10000 health"));
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("SERVING"));
  // By a name the certificate holds, with the address an IP.
  r = Cli(absl::StrCat("--server=", server->address(), " ", ca,
                       " --tls_server_name=localhost health"));
  EXPECT_EQ(r.exit_code, 0) << r.out;
  // Plaintext is refused.
  r = Cli(absl::StrCat("--server=", server->address(),
                       " --timeout_ms=10000 health"));
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_THAT(r.out, HasSubstr("UNAVAILABLE"));
  // A CA file that is not there is bad usage, named.
  r = Cli(absl::StrCat("--server=", server->address(),
                       " --tls_ca_file=/nonexistent/ca.pem health"));
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("--tls_ca_file=/nonexistent/ca.pem"));
}

TEST_F(TlsTest, CliWithAClientCertificateOverMutualTls) {
  auto server = Start(pki_->MutualTlsFlags());
  ASSERT_NE(server, nullptr);
  const std::string ca = "--tls_ca_file=" + pki_->Path("ca.crt");
  Result r = Cli(absl::StrCat("--server=", server->address(), " ", ca,
                              " --timeout_ms=10000 health"));
  EXPECT_EQ(r.exit_code, 1) << r.out;
  r = Cli(absl::StrCat("--server=", server->address(), " ", ca,
                       " --tls_cert_file=", pki_->Path("client.crt"),
                       " --tls_key_file=", pki_->Path("client.key"),
                       " --timeout_ms=10000 health"));
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("SERVING"));
}

// Start-up errors name the flag and the file.
TEST_F(TlsTest, BadTlsFlagsFailStartupWithTheReason) {
  const std::string garbage = pki_->Path("garbage.pem");
  std::ofstream(garbage) << "not a certificate\n";
  const std::string cert = "--tls_cert_file=" + pki_->Path("server.crt");
  const std::string key = "--tls_key_file=" + pki_->Path("server.key");
  const struct {
    std::vector<std::string> flags;
    std::string message;
  } cases[] = {
      {{cert, "--tls_key_file=/nonexistent/server.key"},
       "--tls_key_file=/nonexistent/server.key: cannot read the file"},
      {{"--tls_cert_file=" + garbage, key},
       "--tls_cert_file=" + garbage + ": not a PEM file"},
      // A key where the certificate should be.
      {{"--tls_cert_file=" + pki_->Path("server.key"), key},
       "not a PEM file with a CERTIFICATE"},
      {{cert}, "--tls_cert_file needs --tls_key_file"},
      {{"--tls_client_ca_file=" + pki_->Path("ca.crt")},
       "--tls_client_ca_file needs --tls_cert_file"},
      {{cert, key, "--tls_client_ca_file=/nonexistent/ca.crt"},
       "--tls_client_ca_file=/nonexistent/ca.crt: cannot read the file"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.message);
    std::vector<std::string> flags = c.flags;
    flags.push_back("--ctm_dir=");
    flags.push_back("--allow_no_tables");
    auto started = testing::ServerProcess::Start(KPLAN_SERVER_BINARY, flags);
    ASSERT_FALSE(started.ok());
    EXPECT_THAT(std::string(started.status().message()), HasSubstr(c.message));
  }
}

}  // namespace
}  // namespace kplan
