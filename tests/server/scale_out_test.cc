// Scale-out without a cluster: three kplan-server replicas on loopback
// ports, one client channel with gRPC's round_robin policy over all three.
// Every replica must serve some requests, and every answer must equal a
// single server's.
#include <random>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "gtest/gtest.h"
#include "test_server.h"

namespace kplan {
namespace {

int CountOccurrences(const std::string& text, const std::string& needle) {
  int n = 0;
  for (size_t pos = text.find(needle); pos != std::string::npos;
       pos = text.find(needle, pos + 1)) {
    ++n;
  }
  return n;
}

TEST(ScaleOutTest, RoundRobinSpreadsRequestsAndAnswersAgree) {
  testing::TestServer single;
  testing::TestServer replicas[3];
  ASSERT_TRUE(single.ok());
  std::vector<std::string> addresses;
  for (auto& r : replicas) {
    ASSERT_TRUE(r.ok());
    addresses.push_back(r.process().address());
  }
  grpc::ChannelArguments args;
  args.SetLoadBalancingPolicyName("round_robin");
  auto channel =
      grpc::CreateCustomChannel("ipv4:" + absl::StrJoin(addresses, ","),
                                grpc::InsecureChannelCredentials(), args);
  auto balanced = v1::Planner::NewStub(channel);

  std::mt19937 rng(3);
  std::uniform_int_distribution<int> digit(0, 3);
  constexpr int kRequests = 300;
  for (int i = 0; i < kRequests; ++i) {
    v1::EstimateComplexityRequest request;
    request.mutable_estimator()->set_table("syn-b4");
    request.mutable_estimator()->set_block(8);
    std::string s(20 + i % 50, '0');
    for (char& c : s) c = '0' + digit(rng);
    request.add_sequences(s);
    v1::EstimateComplexityResponse a, b;
    grpc::ClientContext ca, cb;
    ca.set_wait_for_ready(true);  // the first calls may race the connects
    ASSERT_TRUE(balanced->EstimateComplexity(&ca, request, &a).ok());
    ASSERT_TRUE(single.stub().EstimateComplexity(&cb, request, &b).ok());
    ASSERT_EQ(a.SerializeAsString(), b.SerializeAsString()) << s;
  }
  // Each replica logs one line per request before it answers.
  int total = 0;
  for (auto& r : replicas) {
    const int served =
        CountOccurrences(r.process().Log(), "method=EstimateComplexity");
    EXPECT_GT(served, 0) << r.process().address();
    total += served;
  }
  EXPECT_EQ(total, kRequests);
}

}  // namespace
}  // namespace kplan
