#include "client/metrics_scrape.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace kplan::client {
namespace {

using ::testing::HasSubstr;

constexpr char kExposition[] =
    "# HELP kplan_active_searches Searches running now.\n"
    "# TYPE kplan_active_searches gauge\n"
    "kplan_active_searches_total 7\n"
    "kplan_active_searches 3\n"
    "kplan_requests_total{code=\"OK\",method=\"Cops\"} 12 1700000000000\n"
    "kplan_requests_total{code=\"OK\",method=\"Scap\"} 2\n"
    "kplan_broken nope\n";

TEST(FindSampleTest, MatchesTheWholeSeriesNotAPrefix) {
  // "kplan_active_searches_total" comes first and must not match.
  EXPECT_EQ(FindSample(kExposition, "kplan_active_searches").value_or(-1), 3);
}

TEST(FindSampleTest, MatchesLabelSetsAndIgnoresTimestamps) {
  EXPECT_EQ(FindSample(kExposition,
                       "kplan_requests_total{code=\"OK\",method=\"Cops\"}")
                .value_or(-1),
            12);
  EXPECT_EQ(FindSample(kExposition,
                       "kplan_requests_total{code=\"OK\",method=\"Scap\"}")
                .value_or(-1),
            2);
}

TEST(FindSampleTest, MissingSeriesIsNotFound) {
  absl::StatusOr<double> v = FindSample(kExposition, "kplan_requests_total");
  EXPECT_EQ(v.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(v.status().message(), HasSubstr("kplan_requests_total"));
  // Comment lines are not samples.
  EXPECT_EQ(FindSample(kExposition, "# TYPE").status().code(),
            absl::StatusCode::kNotFound);
}

TEST(FindSampleTest, NonNumericValueIsInvalid) {
  absl::StatusOr<double> v = FindSample(kExposition, "kplan_broken");
  EXPECT_EQ(v.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(v.status().message(), HasSubstr("nope"));
}

TEST(HttpGetTest, RefusedConnectionIsUnavailable) {
  // A port that was just free: bind, read it back, close.
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)), 0);
  socklen_t len = sizeof(addr);
  ASSERT_EQ(getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len), 0);
  const int port = ntohs(addr.sin_port);
  close(fd);
  absl::StatusOr<std::string> body = HttpGet("127.0.0.1", port, "/metrics");
  EXPECT_EQ(body.status().code(), absl::StatusCode::kUnavailable);
  EXPECT_THAT(body.status().message(), HasSubstr(std::to_string(port)));
}

}  // namespace
}  // namespace kplan::client
