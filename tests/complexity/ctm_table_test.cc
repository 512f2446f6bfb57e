#include "core/complexity/ctm_table.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "core/complexity/ctm_table_io.h"
#include "core/complexity/ctm_table_set.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "support/test_tables.h"

namespace kplan {
namespace {

constexpr char kSmallTsv[] =
    "# test table\n"
    "0\t2.5\n"
    "00\t3.0\n"
    "01\t3.25\n"
    "000\t5.0\n"
    "001\t5.5\n"
    "010\t6.0\n";  // "011" is absent

TEST(CtmTableTest, ParsesTsvAndFillsMissingWithMaxPlusOne) {
  auto table = ParseCtmTsv(kSmallTsv, "small-b2-d3");
  ASSERT_TRUE(table.ok()) << table.status();
  EXPECT_EQ(table->alphabet(), 2);
  EXPECT_EQ(table->max_length(), 3);
  EXPECT_EQ(table->rows(), 6u);
  EXPECT_EQ(table->rows(3), 3u);
  const Symbol s011[] = {0, 1, 1}, s100[] = {1, 0, 0}, s10[] = {1, 0};
  EXPECT_DOUBLE_EQ(table->Lookup(s011), 7.0);  // absent: max 6.0 + 1
  EXPECT_DOUBLE_EQ(table->Lookup(s100), 7.0);  // "100" normalizes to "011"
  EXPECT_DOUBLE_EQ(table->Lookup(s10), 3.25);
  EXPECT_DOUBLE_EQ(table->MissingValue(3), 7.0);
  EXPECT_DOUBLE_EQ(table->MinValue(3), 5.0);
  EXPECT_EQ(table->provenance().method, "published");
  EXPECT_EQ(table->provenance().source, "test table");
}

TEST(CtmTableTest, AlphabetFromNameOrDigits) {
  auto named = ParseCtmTsv(kSmallTsv, "x-b4-d3");
  ASSERT_TRUE(named.ok());
  EXPECT_EQ(named->alphabet(), 4);
  auto inferred = ParseCtmTsv("0\t1\n01\t2\n012\t3\n000\t2\n", "plain");
  ASSERT_TRUE(inferred.ok()) << inferred.status();
  EXPECT_EQ(inferred->alphabet(), 3);
  auto given = ParseCtmTsv(kSmallTsv, "plain", 5);
  ASSERT_TRUE(given.ok());
  EXPECT_EQ(given->alphabet(), 5);
}

TEST(CtmTableTest, RejectsMalformedTsv) {
  struct Case {
    const char* tsv;
    const char* message;
  } cases[] = {
      {"0\t1\n10\t2\n", "not normalized"},
      {"0\t1\n0\t2\n", "appears twice"},
      {"0\tabc\n", "not a number"},
      {"0 1\n", "string<TAB>bits"},
      {"0\t1\n002\t1\n", "outside the alphabet"},
      {"# only comments\n", "no table rows"},
      {"0\t1\n000\t2\n", "no string of length 2"},
      // One long row: refused before the dense arrays are allocated.
      {"0101010101010101\t1\n", "no string of length 1"},
      {"0\t-1\n", ">= 0"},
  };
  for (const Case& c : cases) {
    auto table = ParseCtmTsv(c.tsv, "bad-b2");
    ASSERT_FALSE(table.ok()) << c.tsv;
    EXPECT_EQ(table.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(table.status().message().find(c.message), absl::string_view::npos)
        << table.status();
  }
}

TEST(CtmTableTest, BinaryRoundTripKeepsValuesPresenceAndProvenance) {
  auto table = testing::MakeTestTable(4, 8, /*seed=*/7, /*missing_every=*/5);
  const std::string bytes = SerializeCtmBinary(*table);
  auto back = ParseCtmBinary(bytes, table->name());
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->alphabet(), 4);
  EXPECT_EQ(back->max_length(), 8);
  EXPECT_EQ(back->rows(), table->rows());
  EXPECT_EQ(back->provenance().method, "synthetic");
  for (int n = 1; n <= 8; ++n) {
    for (uint32_t i = 0; i < table->index().Size(n); ++i) {
      ASSERT_EQ(back->Present(n, i), table->Present(n, i));
      ASSERT_EQ(back->ValueAt(n, i), table->ValueAt(n, i));
    }
  }
  // TSV round trip too: values print with 17 significant digits.
  auto tsv = ParseCtmTsv(SerializeCtmTsv(*table), "again-b4");
  ASSERT_TRUE(tsv.ok()) << tsv.status();
  EXPECT_EQ(tsv->rows(), table->rows());
  for (uint32_t i = 0; i < table->index().Size(8); ++i) {
    ASSERT_EQ(tsv->ValueAt(8, i), table->ValueAt(8, i));
  }
}

TEST(CtmTableTest, ParseCtmTablePicksTheFormatFromTheBytes) {
  auto table = testing::MakeTestTable(2, 4);
  auto binary = ParseCtmTable(SerializeCtmBinary(*table), "t");
  ASSERT_TRUE(binary.ok()) << binary.status();
  EXPECT_EQ(binary->provenance().method, "synthetic");
  auto tsv = ParseCtmTable(kSmallTsv, "small", /*tsv_alphabet=*/3);
  ASSERT_TRUE(tsv.ok()) << tsv.status();
  EXPECT_EQ(tsv->alphabet(), 3);
}

// Found by fuzzing: a provenance text with a line break (free text in a
// binary table) ended its TSV comment line, so the TSV did not parse back.
TEST(CtmTableTest, TsvCommentsStayOnOneLine) {
  auto values = testing::MakeTestTable(2, 3);
  CtmProvenance provenance = values->provenance();
  provenance.source = "line one\n0\t9\r\nline two";
  std::vector<std::vector<double>> rows;
  for (int n = 1; n <= 3; ++n) {
    rows.emplace_back();
    for (uint32_t i = 0; i < values->index().Size(n); ++i) {
      rows.back().push_back(values->ValueAt(n, i));
    }
  }
  auto table = CtmTable::FromValues("t", 2, rows, provenance);
  ASSERT_TRUE(table.ok()) << table.status();
  auto back = ParseCtmTsv(SerializeCtmTsv(*table), "t", 2);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->ValueAt(1, 0), table->ValueAt(1, 0));
}

TEST(CtmTableTest, BinaryDetectsCorruptionAndTruncation) {
  auto table = testing::MakeTestTable(3, 6);
  std::string bytes = SerializeCtmBinary(*table);
  std::string flipped = bytes;
  flipped[bytes.size() / 2] ^= 0x40;
  EXPECT_EQ(ParseCtmBinary(flipped, "t").status().code(),
            absl::StatusCode::kDataLoss);
  EXPECT_EQ(
      ParseCtmBinary(bytes.substr(0, bytes.size() - 9), "t").status().code(),
      absl::StatusCode::kDataLoss);
  EXPECT_EQ(ParseCtmBinary("garbage", "t").status().code(),
            absl::StatusCode::kDataLoss);
}

TEST(CtmTableTest, FilesAndTableSet) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("kplan-ctm-test-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  auto table = testing::MakeTestTable(3, 5);
  ASSERT_TRUE(WriteCtmTable(*table, (dir / "alpha-b3.kctm").string()).ok());
  ASSERT_TRUE(WriteCtmTable(*table, (dir / "beta-b3.tsv").string()).ok());
  CtmTableSet set;
  ASSERT_TRUE(set.AddDirectory(dir.string()).ok());
  EXPECT_EQ(set.Names(), "alpha-b3, beta-b3");
  ASSERT_NE(set.Find("alpha-b3"), nullptr);
  EXPECT_EQ(set.Find("alpha-b3")->rows(), table->rows());
  EXPECT_EQ(set.Find("nope"), nullptr);
  // Two files of one name: the message names both.
  std::filesystem::create_directories(dir / "other");
  ASSERT_TRUE(
      WriteCtmTable(*table, (dir / "other" / "alpha-b3.tsv").string()).ok());
  const absl::Status twice =
      set.AddFile((dir / "other" / "alpha-b3.tsv").string());
  EXPECT_EQ(twice.code(), absl::StatusCode::kAlreadyExists);
  EXPECT_THAT(
      std::string(twice.message()),
      ::testing::AllOf(
          ::testing::HasSubstr("\"alpha-b3\" is already loaded"),
          ::testing::HasSubstr((dir / "alpha-b3.kctm").string()),
          ::testing::HasSubstr((dir / "other" / "alpha-b3.tsv").string())));
  EXPECT_EQ(set.size(), 2u);
  EXPECT_EQ(CtmTableSet().AddDirectory((dir / "missing").string()).code(),
            absl::StatusCode::kNotFound);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace kplan
