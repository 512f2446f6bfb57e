// EstimateComplexity, ListTables and GetServerInfo against a real
// kplan-server over loopback.
#include <random>
#include <thread>

#include "core/complexity/bdm.h"
#include "core/complexity/lz76.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "test_server.h"

namespace kplan {
namespace {

using ::testing::HasSubstr;

class EstimateComplexityTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    server_ = new testing::TestServer({"--max_batch_sequences=50",
                                       "--max_sequence_length=500",
                                       "--max_message_bytes=16384"});
  }
  static void TearDownTestSuite() {
    delete server_;
    server_ = nullptr;
  }
  void SetUp() override { ASSERT_TRUE(server_->ok()); }

  grpc::Status Call(const v1::EstimateComplexityRequest& request,
                    v1::EstimateComplexityResponse* response) {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() +
                         std::chrono::seconds(30));
    return server_->stub().EstimateComplexity(&context, request, response);
  }

  // Expects INVALID_ARGUMENT whose message contains every fragment.
  void ExpectInvalid(const v1::EstimateComplexityRequest& request,
                     std::vector<std::string> fragments) {
    v1::EstimateComplexityResponse response;
    grpc::Status status = Call(request, &response);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT)
        << status.error_message();
    for (const std::string& f : fragments) {
      EXPECT_THAT(status.error_message(), HasSubstr(f));
    }
    EXPECT_EQ(response.results_size(), 0);
  }

  static v1::EstimateComplexityRequest Bdm(const std::string& table,
                                           std::vector<std::string> seqs) {
    v1::EstimateComplexityRequest r;
    r.mutable_estimator()->set_table(table);
    for (auto& s : seqs) r.add_sequences(s);
    return r;
  }

  static testing::TestServer* server_;
};

testing::TestServer* EstimateComplexityTest::server_ = nullptr;

std::string RandomDigits(std::mt19937& rng, int m, int n) {
  std::string s(n, '0');
  std::uniform_int_distribution<int> d(0, m - 1);
  for (char& c : s) c = '0' + d(rng);
  return s;
}

TEST_F(EstimateComplexityTest, ValuesEqualInProcessBdmInRequestOrder) {
  std::mt19937 rng(5);
  struct Case {
    v1::Partition partition;
    int block, param;
  } cases[] = {{v1::PARTITION_RECURSIVE, 8, 2},
               {v1::PARTITION_IGNORE, 5, 0},
               {v1::PARTITION_CORRELATED, 6, 2}};
  for (const Case& c : cases) {
    v1::EstimateComplexityRequest request;
    v1::Estimator* e = request.mutable_estimator();
    e->set_table("syn-b4");
    e->set_partition(c.partition);
    e->set_block(c.block);
    if (c.partition == v1::PARTITION_RECURSIVE) e->set_min_length(c.param);
    if (c.partition == v1::PARTITION_CORRELATED) e->set_shift(c.param);
    for (int i = 0; i < 40; ++i) {
      request.add_sequences(RandomDigits(rng, 4, 1 + (i * 7) % 120));
    }
    v1::EstimateComplexityResponse response;
    ASSERT_TRUE(Call(request, &response).ok());
    ASSERT_EQ(response.results_size(), 40);
    BdmConfig config;
    config.partition = c.partition == v1::PARTITION_IGNORE ? Partition::kIgnore
                       : c.partition == v1::PARTITION_RECURSIVE
                           ? Partition::kRecursive
                           : Partition::kCorrelated;
    config.block = c.block;
    config.min_length = c.param;
    config.shift = c.param;
    auto local = BdmEstimator::Create(server_->b4(), config);
    ASSERT_TRUE(local.ok());
    for (int i = 0; i < 40; ++i) {
      auto symbols = ParseDigits(request.sequences(i), 4);
      EXPECT_DOUBLE_EQ(response.results(i).value(),
                       *local->Estimate(*symbols, nullptr))
          << request.sequences(i);
    }
  }
}

TEST_F(EstimateComplexityTest, FillsDefaultsAndReturnsBlocks) {
  auto request = Bdm("syn-b2", {"0000000000000111", "01"});
  request.set_include_blocks(true);
  v1::EstimateComplexityResponse response;
  ASSERT_TRUE(Call(request, &response).ok());
  const v1::Estimator& e = response.estimator();
  EXPECT_EQ(e.kind(), v1::ESTIMATOR_KIND_BDM);
  EXPECT_EQ(e.partition(), v1::PARTITION_RECURSIVE);
  EXPECT_EQ(e.block(), 10);  // the table's max length is below 12
  EXPECT_EQ(e.min_length(), 2);
  EXPECT_EQ(e.alphabet(), 2);
  ASSERT_EQ(response.results(0).blocks_size(), 2);
  EXPECT_EQ(response.results(0).blocks(0).block(), "0000000000");
  EXPECT_EQ(response.results(0).blocks(1).block(), "000111");
  EXPECT_EQ(response.results(0).blocks(1).count(), 1u);
  const Symbol s[] = {0, 0, 0, 1, 1, 1};
  EXPECT_DOUBLE_EQ(response.results(0).blocks(1).ctm_bits(),
                   server_->b2()->Lookup(s));
}

TEST_F(EstimateComplexityTest, Lz76NeedsNoTable) {
  v1::EstimateComplexityRequest request;
  request.mutable_estimator()->set_kind(v1::ESTIMATOR_KIND_LZ76);
  request.add_sequences("0001101001000101");
  request.add_sequences("8");
  v1::EstimateComplexityResponse response;
  ASSERT_TRUE(Call(request, &response).ok());
  EXPECT_EQ(response.results(0).value(), 6);
  EXPECT_EQ(response.results(1).value(), 1);
  EXPECT_EQ(response.estimator().alphabet(), 9);
}

TEST_F(EstimateComplexityTest, RejectsBadInputNamingFieldAndValue) {
  ExpectInvalid(Bdm("nope", {"01"}),
                {"estimator.table", "\"nope\"", "syn-b2, syn-b4"});
  ExpectInvalid(Bdm("", {"01"}), {"estimator.table is required"});
  ExpectInvalid(Bdm("syn-b2", {"0101", "0121"}),
                {"sequences[1]", "'2'", "position 2", "alphabet 0..1"});
  ExpectInvalid(Bdm("syn-b4", {"01x"}), {"sequences[0]", "'x'"});
  ExpectInvalid(Bdm("syn-b4", {"01", ""}), {"sequences[1] is empty"});
  ExpectInvalid(Bdm("syn-b4", {}), {"sequences must not be empty"});
  ExpectInvalid(Bdm("syn-b4", std::vector<std::string>(51, "0")),
                {"sequences has 51 entries", "limit is 50"});
  ExpectInvalid(Bdm("syn-b4", {std::string(501, '0')}),
                {"sequences[0] has 501 symbols", "limit is 500"});

  auto with = [](auto mutate) {
    auto r = Bdm("syn-b4", {"0123"});
    mutate(r.mutable_estimator());
    return r;
  };
  ExpectInvalid(with([](v1::Estimator* e) { e->set_block(9); }),
                {"estimator.block", "1..8", "got 9"});
  ExpectInvalid(with([](v1::Estimator* e) { e->set_block(0); }),
                {"estimator.block", "got 0"});
  ExpectInvalid(with([](v1::Estimator* e) {
                  e->set_block(4);
                  e->set_min_length(5);
                }),
                {"estimator.min_length", "1..4", "got 5"});
  ExpectInvalid(with([](v1::Estimator* e) { e->set_min_length(0); }),
                {"estimator.min_length", "got 0"});
  ExpectInvalid(with([](v1::Estimator* e) {
                  e->set_partition(v1::PARTITION_CORRELATED);
                  e->set_shift(0);
                }),
                {"estimator.shift", "got 0"});
  ExpectInvalid(
      with([](v1::Estimator* e) { e->set_partition(v1::Partition(9)); }),
      {"estimator.partition", "9"});
  ExpectInvalid(
      with([](v1::Estimator* e) { e->set_kind(v1::EstimatorKind(5)); }),
      {"estimator.kind", "5"});
  ExpectInvalid(with([](v1::Estimator* e) { e->set_alphabet(3); }),
                {"estimator.alphabet 3", "syn-b4"});

  v1::EstimateComplexityRequest lz;
  lz.mutable_estimator()->set_kind(v1::ESTIMATOR_KIND_LZ76);
  lz.mutable_estimator()->set_alphabet(12);
  lz.add_sequences("01");
  ExpectInvalid(lz, {"estimator.alphabet", "got 12"});
  lz.mutable_estimator()->set_alphabet(2);
  lz.set_include_blocks(true);
  ExpectInvalid(lz, {"include_blocks"});
}

TEST_F(EstimateComplexityTest, OversizedMessageIsResourceExhausted) {
  // 40 sequences of 500 symbols fit the batch and length limits but not the
  // 16 KiB message limit.
  auto request =
      Bdm("syn-b4", std::vector<std::string>(40, std::string(500, '1')));
  v1::EstimateComplexityResponse response;
  grpc::Status status = Call(request, &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED)
      << status.error_message();
}

TEST_F(EstimateComplexityTest, ConcurrentCallersGetTheirOwnAnswers) {
  auto local =
      BdmEstimator::Create(server_->b2(), {Partition::kRecursive, 10, 2, 1});
  ASSERT_TRUE(local.ok());
  std::vector<std::thread> threads;
  std::atomic<int> mismatches{0}, failures{0};
  for (int t = 0; t < 8; ++t) {
    threads.emplace_back([&, t] {
      std::mt19937 rng(100 + t);
      for (int i = 0; i < 25; ++i) {
        auto request = Bdm("syn-b2", {RandomDigits(rng, 2, 30 + t)});
        v1::EstimateComplexityResponse response;
        if (!Call(request, &response).ok()) {
          ++failures;
          continue;
        }
        auto symbols = ParseDigits(request.sequences(0), 2);
        if (response.results(0).value() != local->EstimateUnchecked(*symbols)) {
          ++mismatches;
        }
      }
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(failures, 0);
  EXPECT_EQ(mismatches, 0);
}

TEST_F(EstimateComplexityTest, ListTablesAndServerInfo) {
  grpc::ClientContext c1;
  v1::ListTablesResponse tables;
  ASSERT_TRUE(
      server_->stub().ListTables(&c1, v1::ListTablesRequest(), &tables).ok());
  ASSERT_EQ(tables.tables_size(), 2);
  const v1::TableInfo& b4 = tables.tables(1);
  EXPECT_EQ(b4.name(), "syn-b4");
  EXPECT_EQ(b4.alphabet(), 4);
  EXPECT_EQ(b4.max_length(), 8);
  EXPECT_EQ(b4.rows(), server_->b4()->rows());
  EXPECT_LT(b4.rows(), 1u + 2u + 5u + 15u + 51u + 187u + 715u + 2795u);
  EXPECT_EQ(b4.rows_per_length_size(), 8);
  EXPECT_EQ(b4.provenance().method(), "synthetic");

  grpc::ClientContext c2;
  v1::GetServerInfoResponse info;
  ASSERT_TRUE(server_->stub()
                  .GetServerInfo(&c2, v1::GetServerInfoRequest(), &info)
                  .ok());
  EXPECT_FALSE(info.version().empty());
  EXPECT_EQ(info.tables_size(), 2);
  EXPECT_EQ(info.limits().max_batch_sequences(), 50);
  EXPECT_EQ(info.limits().max_sequence_length(), 500);
}

}  // namespace
}  // namespace kplan
