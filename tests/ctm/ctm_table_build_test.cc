// CTM tables built by the engine: the sanity properties of the method, and
// agreement with the published tables when ../shared is available.
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/complexity/ctm_table_io.h"
#include "core/complexity/symbols.h"
#include "core/ctm/counts_to_table.h"
#include "core/ctm/ctm_builder.h"
#include "core/ctm/table_compare.h"
#include "gtest/gtest.h"

namespace kplan::ctm {
namespace {

std::string SharedDir() {
  if (const char* env = std::getenv("KPLAN_SHARED_DIR"); env != nullptr) {
    return env;
  }
  return KPLAN_SHARED_DIR;
}

// The simplest class of each length is the constant string (normalized
// index 0, "00...0"). At length 2 exhaustive spaces give "00" and "01"
// exactly the same probability, so there a tie up to sampling noise (well
// under 0.001 bits for the shipped tables) is allowed.
void ExpectConstantSimplest(const CtmTable& t, int up_to) {
  for (int n = 1; n <= std::min(up_to, t.max_length()); ++n) {
    ASSERT_TRUE(t.Present(n, 0)) << "length " << n;
    for (uint32_t i = 1; i < t.index().Size(n); ++i) {
      if (!t.Present(n, i)) continue;
      if (n <= 2) {
        EXPECT_LE(t.ValueAt(n, 0), t.ValueAt(n, i) + 1e-3) << "length " << n;
      } else {
        EXPECT_LT(t.ValueAt(n, 0), t.ValueAt(n, i))
            << "length " << n << " class " << i;
      }
    }
  }
}

absl::StatusOr<CtmTable> BuildTable(BuildOptions o) {
  absl::StatusOr<BuildResult> r = BuildCtm(o);
  if (!r.ok()) return r.status();
  return CountsToTable(r->counts, "test", r->provenance);
}

BuildOptions FourTwo() {
  BuildOptions o;
  o.states = 4;
  o.symbols = 2;
  o.exhaustive = true;
  o.step_limit = 107;
  o.threads = 2;
  return o;
}

TEST(CtmTableBuildTest, ConstantStringsSimplestExhaustive) {
  absl::StatusOr<CtmTable> t = BuildTable(FourTwo());
  ASSERT_TRUE(t.ok()) << t.status();
  EXPECT_EQ(t->provenance().samples, 11019960576u);
  // Up to length 9; at length 10 the few (4,2) machines that write 10 cells
  // make 0000001010 slightly more frequent than the constant string.
  ExpectConstantSimplest(*t, 9);
}

TEST(CtmTableBuildTest, ConstantStringsSimplestSampled) {
  BuildOptions o;
  o.states = 4;
  o.symbols = 4;
  o.samples = 2'000'000;
  o.step_limit = 500;
  o.max_length = 8;
  o.threads = 2;
  absl::StatusOr<CtmTable> t = BuildTable(o);
  ASSERT_TRUE(t.ok()) << t.status();
  ExpectConstantSimplest(*t, 6);
}

TEST(CtmTableBuildTest, SpearmanBasics) {
  EXPECT_DOUBLE_EQ(SpearmanCorrelation({1, 2, 3, 4}, {10, 20, 30, 40}), 1.0);
  EXPECT_DOUBLE_EQ(SpearmanCorrelation({1, 2, 3, 4}, {4, 3, 2, 1}), -1.0);
  // Ties get average ranks.
  EXPECT_NEAR(SpearmanCorrelation({1, 1, 2, 3}, {1, 2, 3, 4}), 0.9486833, 1e-6);
}

// The BDM comparison: zero against itself, positive against another
// sample, the same figure for the same seed, and a different sequence set
// for another seed or kind.
TEST(CtmTableBuildTest, BdmAgreementIsAFixedFunctionOfItsSeed) {
  BuildOptions o;
  o.states = 4;
  o.symbols = 3;
  o.samples = 1 << 20;
  o.max_length = 12;
  o.threads = 2;
  absl::StatusOr<CtmTable> one = BuildTable(o);
  o.seed = 2;
  absl::StatusOr<CtmTable> two = BuildTable(o);
  ASSERT_TRUE(one.ok() && two.ok());
  auto a = std::make_shared<const CtmTable>(*std::move(one));
  auto b = std::make_shared<const CtmTable>(*std::move(two));
  BdmConfig config;
  auto agreement = [&](std::shared_ptr<const CtmTable> x, SequenceKind kind,
                       uint64_t seed) {
    absl::StatusOr<BdmAgreement> r =
        CompareBdm(a, std::move(x), config, kind, 200, 300, seed);
    EXPECT_TRUE(r.ok()) << r.status();
    return *r;
  };
  const BdmAgreement self = agreement(a, SequenceKind::kStructured, 1);
  EXPECT_EQ(self.mean_abs_diff, 0);
  EXPECT_EQ(self.mean_a, self.mean_b);
  const BdmAgreement other = agreement(b, SequenceKind::kStructured, 1);
  EXPECT_GT(other.mean_abs_diff, 0);
  EXPECT_GE(other.max_abs_diff, other.mean_abs_diff);
  EXPECT_EQ(agreement(b, SequenceKind::kStructured, 1).mean_abs_diff,
            other.mean_abs_diff);
  EXPECT_NE(agreement(b, SequenceKind::kStructured, 2).mean_a, other.mean_a);
  // Structured sequences are simpler than uniform ones.
  EXPECT_LT(other.mean_a, agreement(b, SequenceKind::kUniform, 1).mean_a);
  EXPECT_FALSE(
      CompareBdm(a, b, config, SequenceKind::kUniform, 0, 300, 1).ok());
}

// Binary table from all (4,2) machines against the published (5,2) table.
TEST(CtmTableBuildTest, BinaryAgreesWithPublishedTable) {
  const std::string published = SharedDir() + "/ctm/ctm-b2-d12.tsv";
  if (!std::filesystem::exists(published)) {
    GTEST_SKIP() << published << " is absent; set KPLAN_SHARED_DIR to compare";
  }
  absl::StatusOr<CtmTable> theirs = LoadCtmTable(published, 2);
  ASSERT_TRUE(theirs.ok()) << theirs.status();
  const std::string shipped =
      std::string(KPLAN_SOURCE_DIR) + "/data/ctm/kplan-b2-d12.kctm";
  absl::StatusOr<CtmTable> ours = std::filesystem::exists(shipped)
                                      ? LoadCtmTable(shipped)
                                      : absl::StatusOr<CtmTable>();
  if (!std::filesystem::exists(shipped)) ours = BuildTable(FourTwo());
  ASSERT_TRUE(ours.ok()) << ours.status();
  absl::StatusOr<TableComparison> c = CompareTables(*ours, *theirs);
  ASSERT_TRUE(c.ok()) << c.status();
  std::printf("%s", FormatComparison(*c).c_str());
  // (4,2) resolves 885 of the 4,095 classes with many ties at long lengths;
  // docs/ctm.md has the figures.
  if (ours->provenance().states >= 5) {
    // The shipped exhaustive (5,2) table is the published one: identical
    // values on all but one length-12 class (absent from ours).
    EXPECT_GT(c->overall.spearman, 0.9999);
    EXPECT_GE(c->overall.shared, 4094u);
    EXPECT_LT(c->overall.mean_abs_diff, 1e-9);
  } else {
    EXPECT_GT(c->overall.spearman, 0.9);
  }
}

TEST(CtmTableBuildTest, FourSymbolsAgreeWithPublishedTable) {
  const std::string published = SharedDir() + "/ctm/ctm-b4-d12.tsv";
  const std::string shipped =
      std::string(KPLAN_SOURCE_DIR) + "/data/ctm/kplan-b4-d12.kctm";
  if (!std::filesystem::exists(published)) {
    GTEST_SKIP() << published << " is absent; set KPLAN_SHARED_DIR to compare";
  }
  if (!std::filesystem::exists(shipped)) {
    GTEST_SKIP() << shipped << " is not built yet";
  }
  absl::StatusOr<CtmTable> theirs = LoadCtmTable(published, 4);
  ASSERT_TRUE(theirs.ok()) << theirs.status();
  absl::StatusOr<CtmTable> ours = LoadCtmTable(shipped);
  ASSERT_TRUE(ours.ok()) << ours.status();
  absl::StatusOr<TableComparison> c = CompareTables(*ours, *theirs);
  ASSERT_TRUE(c.ok()) << c.status();
  std::printf("%s", FormatComparison(*c).c_str());
  // Where our sample resolves every class (lengths up to 9) the two
  // distributions agree closely; at lengths 11 and 12 most of our classes
  // were seen a handful of times (the published sample is about 60 times
  // larger), so their values are quantized and noisy. docs/ctm.md has the
  // figures.
  for (const LengthComparison& l : c->lengths) {
    if (l.length < 3 || l.length > 9) continue;
    EXPECT_EQ(l.present_a, l.classes) << "length " << l.length;
    EXPECT_GT(l.spearman, 0.98) << "length " << l.length;
    EXPECT_LT(l.mean_abs_diff, 0.15) << "length " << l.length;
  }
  EXPECT_GT(c->overall.spearman, 0.8);
}

// Every shipped table: a normalized-string table of its alphabet whose
// simplest class at every length is the constant string.
TEST(CtmTableBuildTest, ShippedTablesHaveConstantStringsSimplest) {
  const std::filesystem::path dir =
      std::filesystem::path(KPLAN_SOURCE_DIR) / "data" / "ctm";
  int tables = 0;
  if (std::filesystem::exists(dir)) {
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
      if (entry.path().extension() != ".kctm") continue;
      SCOPED_TRACE(entry.path().string());
      absl::StatusOr<CtmTable> t = LoadCtmTable(entry.path().string());
      ASSERT_TRUE(t.ok()) << t.status();
      // The project's names (kplan-bN-dM), never a published one
      // (ctm-bN-dM): a published table loads beside it.
      EXPECT_EQ(t->name().rfind("kplan-b", 0), 0u) << t->name();
      EXPECT_EQ(t->provenance().symbols, t->alphabet());
      ExpectConstantSimplest(*t, t->max_length());
      ++tables;
    }
  }
  if (tables == 0) GTEST_SKIP() << "no tables in " << dir;
}

}  // namespace
}  // namespace kplan::ctm
