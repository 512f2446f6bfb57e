#include "core/util/read_file.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "absl/status/status.h"
#include "core/util/pem_file.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace kplan {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

class FilesTest : public ::testing::Test {
 protected:
  FilesTest()
      : dir_(std::filesystem::path(::testing::TempDir()) /
             ("kplan-read-file-" + std::to_string(::getpid()))) {
    std::filesystem::create_directories(dir_);
  }
  ~FilesTest() override { std::filesystem::remove_all(dir_); }

  std::string Write(const std::string& name, const std::string& text) {
    const std::string path = (dir_ / name).string();
    std::ofstream(path, std::ios::binary) << text;
    return path;
  }

  std::filesystem::path dir_;
};

TEST_F(FilesTest, ReadsTheWholeFileUpToTheBound) {
  const std::string text("a\0b\nc", 5);
  const std::string path = Write("five", text);
  absl::StatusOr<std::string> read = ReadFileBounded(path, 5);
  ASSERT_TRUE(read.ok()) << read.status();
  EXPECT_EQ(*read, text);
  // Larger than one read step, exactly at the bound.
  const std::string big(200000, 'x');
  absl::StatusOr<std::string> at_bound =
      ReadFileBounded(Write("big", big), 200000);
  ASSERT_TRUE(at_bound.ok()) << at_bound.status();
  EXPECT_EQ(*at_bound, big);
  absl::StatusOr<std::string> empty = ReadFileBounded(Write("empty", ""), 0);
  ASSERT_TRUE(empty.ok()) << empty.status();
  EXPECT_EQ(*empty, "");
}

TEST_F(FilesTest, RefusesAFileAboveTheBound) {
  const std::string path = Write("five", "12345");
  const absl::Status s = ReadFileBounded(path, 4, "--map").status();
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message(), "--map=" + path + ": the file is larger than 4 bytes");
}

TEST_F(FilesTest, FailuresNameTheFile) {
  const std::string missing = (dir_ / "missing").string();
  const absl::Status s = ReadFileBounded(missing, 100, "--spec").status();
  EXPECT_EQ(s.code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(s.message(), "--spec=" + missing +
                             ": cannot read the file: No such file or "
                             "directory");
  // Without `what`, the path alone.
  EXPECT_THAT(std::string(ReadFileBounded(missing, 100).status().message()),
              StartsWith(missing + ": cannot read the file"));
  // A folder opens but cannot be read.
  const absl::Status folder = ReadFileBounded(dir_.string(), 100).status();
  EXPECT_FALSE(folder.ok());
  EXPECT_THAT(std::string(folder.message()), HasSubstr("Is a directory"));
}

TEST_F(FilesTest, ReadsFilesThatReportNoSize) {
  // /proc files have size 0 until read.
  absl::StatusOr<std::string> status =
      ReadFileBounded("/proc/self/status", kMaxProcFileBytes);
  ASSERT_TRUE(status.ok()) << status.status();
  EXPECT_THAT(*status, HasSubstr("VmRSS:"));
  EXPECT_EQ(ReadFileBounded("/proc/self/status", 10).status().code(),
            absl::StatusCode::kInvalidArgument);
}

constexpr char kCert[] =
    "-----BEGIN CERTIFICATE-----\nMIIB\n-----END CERTIFICATE-----\n";
constexpr char kKey[] =
    "-----BEGIN PRIVATE KEY-----\nMIIE\n-----END PRIVATE KEY-----\n";

TEST_F(FilesTest, PemFilesHoldTheirLabel) {
  absl::StatusOr<std::string> cert =
      ReadPemFile(Write("c.crt", kCert), "CERTIFICATE", "--tls_cert_file");
  ASSERT_TRUE(cert.ok()) << cert.status();
  EXPECT_EQ(*cert, kCert);
  // "RSA PRIVATE KEY" and CRLF lines are keys too.
  EXPECT_TRUE(ReadPemFile(Write("rsa.key",
                                "-----BEGIN RSA PRIVATE KEY-----\r\nMIIE\r\n"
                                "-----END RSA PRIVATE KEY-----\r\n"),
                          "PRIVATE KEY", "--tls_key_file")
                  .ok());
  // A key where a certificate should be.
  const std::string key = Write("k.key", kKey);
  const absl::Status wrong =
      ReadPemFile(key, "CERTIFICATE", "--tls_cert_file").status();
  EXPECT_EQ(wrong.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(wrong.message(),
            "--tls_cert_file=" + key +
                ": not a PEM file with a CERTIFICATE (-----BEGIN "
                "...CERTIFICATE-----)");
  EXPECT_THAT(std::string(ReadPemFile(Write("garbage", "not a certificate\n"),
                                      "CERTIFICATE", "--tls_ca_file")
                              .status()
                              .message()),
              HasSubstr(": not a PEM file"));
}

TEST_F(FilesTest, PemKeysMustNotBeEncrypted) {
  for (const char* text :
       {"-----BEGIN ENCRYPTED PRIVATE KEY-----\nMIIE\n"
        "-----END ENCRYPTED PRIVATE KEY-----\n",
        "-----BEGIN RSA PRIVATE KEY-----\nProc-Type: 4,ENCRYPTED\nMIIE\n"
        "-----END RSA PRIVATE KEY-----\n"}) {
    const std::string path = Write("enc.key", text);
    const absl::Status s =
        ReadPemFile(path, "PRIVATE KEY", "--tls_key_file").status();
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
    EXPECT_EQ(s.message(), "--tls_key_file=" + path +
                               ": the key is encrypted; give an unencrypted "
                               "key");
  }
  EXPECT_EQ(ReadPemFile((dir_ / "none").string(), "PRIVATE KEY", "--k")
                .status()
                .code(),
            absl::StatusCode::kNotFound);
}

}  // namespace
}  // namespace kplan
