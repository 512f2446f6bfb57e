// Checks BDM against the published Python implementation's reference
// values (printed with 12 significant digits) (shared/vectors/bdm-pybdm.tsv
// over shared/ctm/). Skips when the shared data is absent.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>

#include "absl/strings/numbers.h"
#include "absl/strings/str_split.h"
#include "core/complexity/bdm.h"
#include "core/complexity/ctm_table_io.h"
#include "gtest/gtest.h"
#include "support/test_tables.h"

namespace kplan {
namespace {

TEST(PyBdmVectorsTest, EveryRowMatchesToPrintedPrecision) {
  const std::string shared = testing::SharedDir();
  if (shared.empty()) {
    GTEST_SKIP() << "shared reference data not found (set KPLAN_SHARED_DIR)";
  }
  std::map<int, std::shared_ptr<const CtmTable>> tables;
  for (int m : {2, 4}) {
    auto t =
        LoadCtmTable(shared + "/ctm/ctm-b" + std::to_string(m) + "-d12.tsv");
    ASSERT_TRUE(t.ok()) << t.status();
    tables[m] = std::make_shared<const CtmTable>(*std::move(t));
  }
  std::ifstream in(shared + "/vectors/bdm-pybdm.tsv");
  ASSERT_TRUE(in) << "cannot open bdm-pybdm.tsv";
  std::string line;
  int rows = 0;
  double max_abs_error = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> f = absl::StrSplit(line, '\t');
    ASSERT_EQ(f.size(), 6u) << line;
    int m, block, param;
    double want;
    ASSERT_TRUE(absl::SimpleAtoi(f[0], &m) && absl::SimpleAtoi(f[2], &block) &&
                absl::SimpleAtoi(f[3], &param) && absl::SimpleAtod(f[5], &want))
        << line;
    BdmConfig config;
    config.partition = *ParsePartition(f[1]);
    config.block = block;
    config.min_length = param;
    config.shift = param;
    auto estimator = BdmEstimator::Create(tables.at(m), config);
    ASSERT_TRUE(estimator.ok()) << estimator.status() << " in " << line;
    auto seq = ParseDigits(f[4], m);
    ASSERT_TRUE(seq.ok()) << seq.status();
    auto got = estimator->Estimate(*seq);
    ASSERT_TRUE(got.ok()) << got.status() << " in " << line;
    // The file prints 12 significant digits, so allow half a unit of the
    // last printed digit on top of 1e-9.
    EXPECT_NEAR(*got, want, 1e-9 + 5e-12 * std::abs(want)) << line;
    max_abs_error = std::max(max_abs_error, std::abs(*got - want));
    ++rows;
  }
  EXPECT_EQ(rows, 3000);
  std::printf("3000 PyBDM rows, largest absolute difference %.3g\n",
              max_abs_error);
}

}  // namespace
}  // namespace kplan
