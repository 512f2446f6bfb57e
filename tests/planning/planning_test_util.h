// Planning test support: grid automata, the shared alphabet-4 table (loaded
// once per test binary) and the COPS reference vector.
#ifndef KPLAN_TESTS_PLANNING_PLANNING_TEST_UTIL_H_
#define KPLAN_TESTS_PLANNING_PLANNING_TEST_UTIL_H_

#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "core/automaton/grid_world.h"
#include "core/complexity/ctm_table_io.h"
#include "support/test_tables.h"

namespace kplan::testing {

inline std::shared_ptr<const Automaton> MakeGrid(const GridSpec& spec) {
  absl::StatusOr<Automaton> m = MakeGridWorld(spec);
  if (!m.ok()) std::abort();
  return std::make_shared<const Automaton>(*std::move(m));
}

// ctm-b4-d12 from the shared data, or null if the data is absent.
inline std::shared_ptr<const CtmTable> SharedB4Table() {
  static const std::shared_ptr<const CtmTable>* table = [] {
    auto* t = new std::shared_ptr<const CtmTable>;
    const std::string dir = SharedDir();
    if (!dir.empty()) {
      absl::StatusOr<CtmTable> loaded =
          LoadCtmTable(dir + "/ctm/ctm-b4-d12.tsv");
      if (loaded.ok()) {
        *t = std::make_shared<const CtmTable>(*std::move(loaded));
      }
    }
    return t;
  }();
  return *table;
}

struct VectorEntry {
  int rank = 0;
  double complexity = 0;
  std::string actions;
};

// Reads the "found" list of cops-grid10-b4.json (a fixed, simple layout:
// "rank", "complexity" and "actions" keys in that order per entry).
inline std::vector<VectorEntry> ReadCopsVector(const std::string& path) {
  std::ifstream in(path);
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  std::vector<VectorEntry> out;
  size_t pos = 0;
  while ((pos = text.find("\"rank\":", pos)) != std::string::npos) {
    VectorEntry e;
    e.rank = std::stoi(text.substr(pos + 7));
    const size_t c = text.find("\"complexity\":", pos);
    e.complexity = std::stod(text.substr(c + 13));
    const size_t a = text.find("\"actions\":", c);
    const size_t q1 = text.find('"', a + 10);
    const size_t q2 = text.find('"', q1 + 1);
    e.actions = text.substr(q1 + 1, q2 - q1 - 1);
    out.push_back(e);
    pos = q2;
  }
  return out;
}

inline std::string Digits(const std::vector<int>& actions) {
  std::string s;
  for (int a : actions) s.push_back(static_cast<char>('0' + a));
  return s;
}

}  // namespace kplan::testing

#endif  // KPLAN_TESTS_PLANNING_PLANNING_TEST_UTIL_H_
