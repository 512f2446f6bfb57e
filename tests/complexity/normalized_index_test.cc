#include "core/complexity/normalized_index.h"

#include <map>
#include <string>
#include <vector>

#include "gtest/gtest.h"

namespace kplan {
namespace {

// Every string of length n over m symbols, in lexicographic order.
std::vector<std::vector<Symbol>> AllStrings(int m, int n) {
  std::vector<std::vector<Symbol>> out;
  std::vector<Symbol> s(n, 0);
  while (true) {
    out.push_back(s);
    int i = n - 1;
    while (i >= 0 && s[i] == m - 1) s[i--] = 0;
    if (i < 0) break;
    ++s[i];
  }
  return out;
}

std::vector<Symbol> Normalize(const std::vector<Symbol>& s) {
  std::map<Symbol, Symbol> label;
  std::vector<Symbol> out;
  for (Symbol c : s) {
    auto it = label.emplace(c, static_cast<Symbol>(label.size())).first;
    out.push_back(it->second);
  }
  return out;
}

TEST(NormalizedIndexTest, DenseLexicographicNumberingOfNormalizedStrings) {
  for (int m = 2; m <= 4; ++m) {
    auto index = NormalizedIndex::Create(m, 7);
    ASSERT_TRUE(index.ok()) << index.status();
    for (int n = 1; n <= 7; ++n) {
      // Normalized strings in lexicographic order, deduplicated: keyed by
      // their value as base-m numbers, which orders strings of one length
      // lexicographically.
      std::map<uint64_t, std::vector<Symbol>> classes;
      for (const auto& s : AllStrings(m, n)) {
        std::vector<Symbol> normalized = Normalize(s);
        uint64_t key = 0;
        for (Symbol c : normalized) key = key * m + c;
        classes[key] = std::move(normalized);
      }
      ASSERT_EQ(index->Size(n), classes.size()) << "m=" << m << " n=" << n;
      uint32_t expected = 0;
      for (auto& [unused, normalized] : classes) {
        EXPECT_EQ(index->IndexOf(normalized), expected);
        std::vector<Symbol> back(n);
        index->StringAt(n, expected, back.data());
        EXPECT_EQ(back, normalized);
        ++expected;
      }
      // Any labeling ranks like its normalized form.
      for (const auto& s : AllStrings(m, n)) {
        EXPECT_EQ(index->IndexOf(s), index->IndexOf(Normalize(s)));
      }
    }
  }
}

TEST(NormalizedIndexTest, ChildExtendsByOneLabel) {
  auto index = NormalizedIndex::Create(3, 6);
  ASSERT_TRUE(index.ok());
  for (int n = 1; n < 6; ++n) {
    for (uint32_t i = 0; i < index->Size(n); ++i) {
      std::vector<Symbol> s(n + 1);
      index->StringAt(n, i, s.data());
      int distinct = 0;
      for (int j = 0; j < n; ++j) distinct = std::max(distinct, s[j] + 1);
      for (int label = 0; label <= distinct && label < 3; ++label) {
        s[n] = static_cast<Symbol>(label);
        EXPECT_EQ(index->Child(n, i, label), index->IndexOf(s));
      }
    }
  }
}

TEST(NormalizedIndexTest, DistinctCountsTheLabelsOfEachString) {
  for (int m : {2, 3, 5}) {
    auto index = NormalizedIndex::Create(m, 7);
    ASSERT_TRUE(index.ok());
    for (int n = 1; n <= 7; ++n) {
      for (uint32_t i = 0; i < index->Size(n); ++i) {
        Symbol s[NormalizedIndex::kMaxLength];
        index->StringAt(n, i, s);
        int distinct = 0;
        for (int j = 0; j < n; ++j) distinct = std::max(distinct, s[j] + 1);
        ASSERT_EQ(index->Distinct(n, i), distinct)
            << "m=" << m << " n=" << n << " i=" << i;
      }
    }
  }
}

TEST(NormalizedIndexTest, KnownSizes) {
  // Sums of Stirling numbers of the second kind.
  auto four = NormalizedIndex::Create(4, 12);
  ASSERT_TRUE(four.ok());
  EXPECT_EQ(four->Size(12), 1u + 2047u + 86526u + 611501u);
  auto two = NormalizedIndex::Create(2, 12);
  ASSERT_TRUE(two.ok());
  EXPECT_EQ(two->Size(12), 2048u);
}

TEST(NormalizedIndexTest, RejectsBadShapes) {
  EXPECT_EQ(NormalizedIndex::Create(1, 5).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(NormalizedIndex::Create(10, 5).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(NormalizedIndex::Create(2, 0).status().code(),
            absl::StatusCode::kInvalidArgument);
  auto too_big = NormalizedIndex::Create(9, 16);
  ASSERT_FALSE(too_big.ok());
  EXPECT_NE(too_big.status().message().find("max_length 16"),
            absl::string_view::npos);
}

}  // namespace
}  // namespace kplan
