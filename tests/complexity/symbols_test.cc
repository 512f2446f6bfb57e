#include "core/complexity/symbols.h"

#include <optional>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace kplan {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

TEST(SymbolsTest, ParseDigitsNamesTheSymbolAndItsPosition) {
  absl::StatusOr<std::vector<Symbol>> s = ParseDigits("0120", 3);
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_THAT(*s, ElementsAre(0, 1, 2, 0));

  s = ParseDigits("0102", 2);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(s.status().message(),
            "symbol '2' at position 3 is outside the alphabet 0..1");
  // Non-digits are escaped, never raw.
  s = ParseDigits("01\n", 4);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.status().message(), HasSubstr("symbol '\\n' at position 2"));
  s = ParseDigits("0a", 9);
  EXPECT_THAT(s.status().message(), HasSubstr("'a' at position 1"));
}

TEST(SymbolsTest, ParseDigitsIntoReusesTheBuffer) {
  std::vector<Symbol> buffer;
  ASSERT_TRUE(ParseDigits("3210", 4, &buffer).ok());
  EXPECT_THAT(buffer, ElementsAre(3, 2, 1, 0));
  ASSERT_TRUE(ParseDigits("11", 4, &buffer).ok());
  EXPECT_THAT(buffer, ElementsAre(1, 1));
  EXPECT_FALSE(ParseDigits("14", 4, &buffer).ok());
}

TEST(SymbolsTest, FormatDigits) {
  const std::vector<Symbol> symbols = {0, 8, 3};
  EXPECT_EQ(FormatDigits(symbols), "083");
  const std::vector<int> actions = {4, 0, 1};
  EXPECT_EQ(FormatDigits(actions, 5), std::optional<std::string>("401"));
  EXPECT_EQ(FormatDigits(actions, kMaxAlphabet),
            std::optional<std::string>("401"));
  // More symbols than digits an estimator reads: no digit form.
  EXPECT_EQ(FormatDigits(actions, kMaxAlphabet + 1), std::nullopt);
  EXPECT_EQ(FormatDigits(std::vector<int>{}, 2),
            std::optional<std::string>(""));
}

TEST(SymbolsTest, CheckAlphabet) {
  EXPECT_TRUE(CheckAlphabet(kMinAlphabet).ok());
  EXPECT_TRUE(CheckAlphabet(kMaxAlphabet).ok());
  EXPECT_EQ(CheckAlphabet(12).message(), "alphabet must be in 2..9, got 12");
  EXPECT_EQ(CheckAlphabet(1).code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace kplan
