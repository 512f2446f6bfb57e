#include "core/planning/admissible_set.h"

#include <algorithm>
#include <queue>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_format.h"
#include "core/complexity/incremental_bdm.h"
#include "core/planning/completion_bound.h"

namespace kplan {

void AdmissibleSet::Finish() {
  std::sort(codes_.begin(), codes_.end());
  codes_.erase(std::unique(codes_.begin(), codes_.end()), codes_.end());
  lcp_.assign(codes_.size(), 0);
  for (size_t i = 1; i < codes_.size(); ++i) {
    int d = 0;
    while (d < length_ && CodeSymbol(codes_[i], length_, d) ==
                              CodeSymbol(codes_[i - 1], length_, d)) {
      ++d;
    }
    lcp_[i] = static_cast<uint8_t>(d);
  }
  total_ = 1;
  for (int i = 0; i < length_; ++i) total_ *= num_actions_;
  trie_.clear();
  if (codes_.empty()) return;
  const int m = num_actions_;
  trie_.assign(m, 0);
  uint32_t path[StageClasses::kMaxLength + 1];  // node at each depth
  path[0] = 0;
  for (size_t i = 0; i < codes_.size(); ++i) {
    for (int d = lcp_[i]; d < length_; ++d) {
      const int a = CodeSymbol(codes_[i], length_, d);
      const size_t slot = size_t{path[d]} * m + a;
      if (d == length_ - 1) {
        trie_[slot] = kLeaf;
      } else {
        const uint32_t node = static_cast<uint32_t>(trie_.size() / m);
        trie_[slot] = node;
        trie_.resize(trie_.size() + m, 0);
        path[d + 1] = node;
      }
    }
  }
}

absl::StatusOr<AdmissibleSet> AdmissibleSet::FromClasses(
    const StageClasses& classes, double limit, int64_t max_sequences) {
  AdmissibleSet set;
  set.length_ = classes.length();
  set.num_actions_ = classes.num_actions();
  const uint64_t count = classes.SequencesAtMost(limit);
  if (count == classes.total_sequences()) {
    set.all_ = true;
    set.total_ = count;
    return set;
  }
  if (count > static_cast<uint64_t>(max_sequences)) {
    return absl::ResourceExhaustedError(absl::StrFormat(
        "limit %g admits %d sequences of length %d, more than max_sequences "
        "= %d",
        limit, count, set.length_, max_sequences));
  }
  set.codes_.reserve(count);
  const size_t n = classes.ClassesAtMost(limit);
  for (size_t i = 0; i < n; ++i) {
    classes.ForEachLabeling(
        i, [&](SequenceCode code) { set.codes_.push_back(code); });
  }
  set.Finish();
  return set;
}

AdmissibleSet AdmissibleSet::FromCodes(int num_actions, int length,
                                       std::vector<SequenceCode> codes) {
  AdmissibleSet set;
  set.length_ = length;
  set.num_actions_ = num_actions;
  set.codes_ = std::move(codes);
  set.Finish();
  if (set.codes_.size() == set.total_) {
    set.all_ = true;
    set.codes_.clear();
    set.lcp_.clear();
    set.trie_.clear();
  }
  return set;
}

absl::StatusOr<AdmissibleSet> AdmissibleSet::Search(
    std::shared_ptr<const CtmTable> table, BdmConfig config, int num_actions,
    int length, double limit, AdmissibleSearch order, double margin,
    int64_t max_nodes) {
  if (table == nullptr) return absl::InvalidArgumentError("table is missing");
  if (length < 1 || length > StageClasses::kMaxLength) {
    return absl::InvalidArgumentError(
        absl::StrFormat("stage length must be in 1..%d, got %d",
                        StageClasses::kMaxLength, length));
  }
  if (num_actions < 1 || num_actions > table->alphabet()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "num_actions must be in 1..%d (the table alphabet), got %d",
        table->alphabet(), num_actions));
  }
  if (!(margin >= 0)) {
    return absl::InvalidArgumentError(
        absl::StrFormat("margin must be >= 0, got %g", margin));
  }
  absl::StatusOr<IncrementalBdm> bdm = IncrementalBdm::Create(table, config);
  if (!bdm.ok()) return bdm.status();
  absl::StatusOr<CompletionBound> bound =
      CompletionBound::Create(table, config, static_cast<uint32_t>(length));
  if (!bound.ok()) return bound.status();

  struct Entry {
    double cost;
    SequenceCode code;
    BdmPrefix prefix;
  };
  // Min-heap on (cost, code): deterministic.
  auto greater = [](const Entry& a, const Entry& b) {
    if (a.cost != b.cost) return a.cost > b.cost;
    return a.code > b.code;
  };
  std::priority_queue<Entry, std::vector<Entry>, decltype(greater)> open(
      greater);
  AdmissibleSet set;
  set.length_ = length;
  set.num_actions_ = num_actions;
  set.certified_ = order == AdmissibleSearch::kBound;
  const double stop =
      order == AdmissibleSearch::kBound ? limit : limit + margin;
  open.push(Entry{0.0, 0, bdm->Empty()});
  while (!open.empty()) {
    const Entry e = open.top();
    if (e.cost > stop) break;
    open.pop();
    if (max_nodes > 0 && set.nodes_expanded_ >= max_nodes) {
      return absl::ResourceExhaustedError(absl::StrFormat(
          "admissible-set search exceeded max_nodes = %d", max_nodes));
    }
    ++set.nodes_expanded_;
    if (static_cast<int>(e.prefix.length) == length) {
      if (bdm->Cost(e.prefix) <= limit) set.codes_.push_back(e.code);
      continue;
    }
    const bool terminal = static_cast<int>(e.prefix.length) + 1 == length;
    for (int a = 0; a < num_actions; ++a) {
      Entry child{0, (e.code << 4) | static_cast<SequenceCode>(a),
                  bdm->Extend(e.prefix, static_cast<Symbol>(a))};
      if (order == AdmissibleSearch::kMargin || terminal) {
        child.cost = bdm->Cost(child.prefix);
      } else {
        child.cost = std::max(e.cost, bound->Bound(*bdm, child.prefix));
      }
      open.push(child);
    }
  }
  set.Finish();
  if (set.codes_.size() == set.total_) {
    set.all_ = true;
    set.codes_.clear();
    set.lcp_.clear();
    set.trie_.clear();
  }
  return set;
}

}  // namespace kplan
