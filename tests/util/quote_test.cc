#include "core/util/quote.h"

#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace kplan {
namespace {

using ::testing::EndsWith;
using ::testing::StartsWith;

TEST(QuoteTest, EscapesAndQuotes) {
  EXPECT_EQ(Quote("stay"), "\"stay\"");
  EXPECT_EQ(Quote(""), "\"\"");
  EXPECT_EQ(Quote("a\nb"), "\"a\\nb\"");
  EXPECT_EQ(Quote("say \"hi\"\\"), "\"say \\\"hi\\\"\\\\\"");
  EXPECT_EQ(Quote("\x1b[31m"), "\"\\x1b[31m\"");
  EXPECT_EQ(Quote(std::string("a\0z", 3)), "\"a\\x00z\"");
  // A hex digit right after a hex escape is escaped too (unambiguous).
  EXPECT_EQ(Quote(std::string("a\0b", 3)), "\"a\\x00\\x62\"");
  EXPECT_EQ(Quote("\xc3\xa9"), "\"\\xc3\\xa9\"");
}

TEST(QuoteTest, KeepsAPrefixAndTheLength) {
  const std::string exact(kQuotePrefixBytes, 'a');
  EXPECT_EQ(Quote(exact), "\"" + exact + "\"");
  const std::string long_name = "\n\x1b[31m" + std::string(9000, 'x');
  const std::string q = Quote(long_name);
  EXPECT_THAT(q, StartsWith("\"\\n\\x1b[31mxxx"));
  EXPECT_THAT(q, EndsWith("xxx...\" (9006 bytes)"));
  EXPECT_EQ(q.find('\n'), std::string::npos);
  EXPECT_EQ(Quote("abcdef", 3), "\"abc...\" (6 bytes)");
  // Worst case: every byte hex-escaped.
  const std::string binary(10000, '\x01');
  EXPECT_LE(Quote(binary).size(), 4 * kQuotePrefixBytes + 40);
  for (char c : Quote(binary)) {
    EXPECT_TRUE(c >= 0x20 && c < 0x7f) << static_cast<int>(c);
  }
}

TEST(QuoteTest, QuoteIfNeededLeavesPlainTokensBare) {
  EXPECT_EQ(QuoteIfNeeded("kplan-b4-d12"), "kplan-b4-d12");
  EXPECT_EQ(QuoteIfNeeded("ipv4:127.0.0.1:5000"), "ipv4:127.0.0.1:5000");
  EXPECT_EQ(QuoteIfNeeded("ipv6:[::1]:5000"), "ipv6:[::1]:5000");
  EXPECT_EQ(QuoteIfNeeded("1e-05"), "1e-05");
  EXPECT_EQ(QuoteIfNeeded(""), "\"\"");
  EXPECT_EQ(QuoteIfNeeded("a b"), "\"a b\"");
  EXPECT_EQ(QuoteIfNeeded("x code=OK"), "\"x code=OK\"");
  EXPECT_EQ(QuoteIfNeeded("x\ny"), "\"x\\ny\"");
  const std::string long_token(200, 'a');
  EXPECT_THAT(QuoteIfNeeded(long_token), EndsWith("...\" (200 bytes)"));
}

TEST(QuoteTest, TruncateKeepsTheBound) {
  EXPECT_EQ(Truncate("short", 32), "short");
  const std::string text(5000, 'm');
  const std::string cut = Truncate(text, 1024);
  EXPECT_EQ(cut.size(), 1024u);
  EXPECT_THAT(cut, EndsWith("mmm... (5000 bytes)"));
  EXPECT_EQ(Truncate(std::string(1024, 'm'), 1024), std::string(1024, 'm'));
}

}  // namespace
}  // namespace kplan
