// Test support: small CTM tables built in-process, and the location of the
// optional shared reference data.
#ifndef KPLAN_TESTS_SUPPORT_TEST_TABLES_H_
#define KPLAN_TESTS_SUPPORT_TEST_TABLES_H_

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "core/complexity/ctm_table.h"

namespace kplan::testing {

// A complete table whose values grow with length and vary pseudo-randomly
// (seeded) within a length; every `missing_every`-th string is absent. Named
// `name`, or "test-b<alphabet>" when it is empty.
inline std::shared_ptr<const CtmTable> MakeTestTable(int alphabet,
                                                     int max_length,
                                                     uint32_t seed = 1,
                                                     int missing_every = 0,
                                                     std::string name = "") {
  auto index = NormalizedIndex::Create(alphabet, max_length);
  if (!index.ok()) std::abort();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(0.0, 3.0);
  std::vector<std::vector<double>> values(max_length);
  for (int n = 1; n <= max_length; ++n) {
    values[n - 1].resize(index->Size(n));
    for (size_t i = 0; i < values[n - 1].size(); ++i) {
      const bool absent = missing_every > 0 && i > 0 && i % missing_every == 0;
      values[n - 1][i] = absent ? std::numeric_limits<double>::quiet_NaN()
                                : 2.5 * n + jitter(rng);
    }
  }
  CtmProvenance provenance;
  provenance.method = "synthetic";
  if (name.empty()) name = "test-b" + std::to_string(alphabet);
  auto table = CtmTable::FromValues(std::move(name), alphabet,
                                    std::move(values), provenance);
  if (!table.ok()) std::abort();
  return std::make_shared<const CtmTable>(*std::move(table));
}

// The shared reference data directory (env KPLAN_SHARED_DIR overrides the
// build-time default), or "" if it does not exist.
inline std::string SharedDir() {
  const char* env = std::getenv("KPLAN_SHARED_DIR");
  std::string dir = env != nullptr ? env : KPLAN_SHARED_DIR;
  std::error_code ec;
  return std::filesystem::is_directory(dir, ec) ? dir : "";
}

}  // namespace kplan::testing

#endif  // KPLAN_TESTS_SUPPORT_TEST_TABLES_H_
