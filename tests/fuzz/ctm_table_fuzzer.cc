// Fuzzes CTM table loading from bytes: ParseCtmTsv, ParseCtmBinary (values
// and counts versions), ParseCtmCounts and the format-sniffing ParseCtmTable,
// then round-trips every table and every counts file that loads.
//
// Input: [mode][name][alphabet] then the file contents. Mode 3 appends the
// binary format's checksum to the contents, so mutations reach the parser
// behind the checksum instead of stopping at it. For every table that loads
// it checks: both serializations parse back to the same table, and the
// normalized index is a bijection (StringAt / IndexOf / Child agree).
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "absl/strings/str_split.h"
#include "core/complexity/ctm_table_io.h"
#include "fuzz/fuzz_input.h"

namespace kplan::fuzz {
namespace {

// Tables with more normalized strings than this are valid but slow to
// build and compare; the fuzzer skips them (they only exercise the same
// loops longer).
constexpr uint64_t kMaxStrings = uint64_t{1} << 16;

// The checksum of the binary format (ctm_table_io.cc): FNV-1a over 8-byte
// little-endian words, the last one zero-padded.
uint64_t Checksum(absl::string_view data) {
  uint64_t h = 0xcbf29ce484222325ULL;
  for (size_t i = 0; i < data.size(); i += 8) {
    uint64_t w = 0;
    std::memcpy(&w, data.data() + i, std::min<size_t>(8, data.size() - i));
    h = (h ^ w) * 0x100000001b3ULL;
  }
  return h;
}

// Normalized strings of lengths 1..max_length over `alphabet` symbols,
// counted without building an index (that is the slow part being avoided).
// 0 where NormalizedIndex::Create() refuses the shape anyway.
uint64_t StringCount(int alphabet, int max_length) {
  if (alphabet < kMinAlphabet || alphabet > kMaxAlphabet || max_length < 1 ||
      max_length > NormalizedIndex::kMaxLength) {
    return 0;
  }
  // ways[k]: strings of the current length that use k labels.
  std::vector<uint64_t> ways(alphabet + 1, 0);
  ways[1] = 1;
  uint64_t total = 1;
  for (int n = 2; n <= max_length; ++n) {
    std::vector<uint64_t> next(alphabet + 1, 0);
    for (int k = 1; k <= alphabet; ++k) {
      next[k] += ways[k] * k;                    // reuse a label
      if (k < alphabet) next[k + 1] += ways[k];  // a new label
    }
    ways = std::move(next);
    uint64_t size = 0;
    for (uint64_t w : ways) size += w;
    if (size > NormalizedIndex::kMaxStringsPerLength) return 0;
    total += size;
  }
  return total;
}

// Upper bound on the strings a TSV would make the parser allocate: the
// longest first field at the largest alphabet the parser may pick.
bool TsvTooLarge(absl::string_view tsv) {
  int longest = 0;
  for (absl::string_view line : absl::StrSplit(tsv, '\n')) {
    const size_t tab = line.find('\t');
    if (tab != absl::string_view::npos) {
      longest = std::max(longest, static_cast<int>(tab));
    }
  }
  return StringCount(kMaxAlphabet, std::min(longest, 16)) > kMaxStrings;
}

bool BinaryTooLarge(absl::string_view bin) {
  if (bin.size() < 20) return false;
  uint32_t alphabet, max_length;
  std::memcpy(&alphabet, bin.data() + 12, 4);
  std::memcpy(&max_length, bin.data() + 16, 4);
  if (alphabet > kMaxAlphabet || max_length > 16) return false;
  return StringCount(static_cast<int>(alphabet), static_cast<int>(max_length)) >
         kMaxStrings;
}

void CheckSame(const CtmTable& a, const CtmTable& b) {
  FUZZ_CHECK(a.alphabet() == b.alphabet());
  FUZZ_CHECK(a.max_length() == b.max_length());
  FUZZ_CHECK(a.rows() == b.rows());
  for (int n = 1; n <= a.max_length(); ++n) {
    FUZZ_CHECK(a.index().Size(n) == b.index().Size(n));
    FUZZ_CHECK(a.MissingValue(n) == b.MissingValue(n));
    FUZZ_CHECK(a.MinValue(n) == b.MinValue(n));
    for (uint32_t i = 0; i < a.index().Size(n); ++i) {
      FUZZ_CHECK(a.Present(n, i) == b.Present(n, i));
      FUZZ_CHECK(a.ValueAt(n, i) == b.ValueAt(n, i));
    }
  }
}

void CheckTable(const CtmTable& table) {
  const NormalizedIndex& index = table.index();
  uint64_t rows = 0;
  Symbol buf[NormalizedIndex::kMaxLength + 1];
  for (int n = 1; n <= table.max_length(); ++n) {
    FUZZ_CHECK(table.rows(n) >= 1);
    rows += table.rows(n);
    // <=, not <: past 2^53, largest + 1 rounds back to the largest.
    FUZZ_CHECK(table.MinValue(n) >= 0 &&
               table.MinValue(n) <= table.MissingValue(n));
    for (uint32_t i = 0; i < index.Size(n); ++i) {
      const double v = table.ValueAt(n, i);
      FUZZ_CHECK(std::isfinite(v) && v >= table.MinValue(n));
      if (!table.Present(n, i)) FUZZ_CHECK(v == table.MissingValue(n));
      index.StringAt(n, i, buf);
      FUZZ_CHECK(index.IndexOf(absl::MakeConstSpan(buf, n)) == i);
      FUZZ_CHECK(table.Lookup(absl::MakeConstSpan(buf, n)) == v);
      if (n == table.max_length()) continue;
      int distinct = 0;
      for (int k = 0; k < n; ++k) distinct = std::max(distinct, buf[k] + 1);
      for (int label = 0; label <= distinct && label < table.alphabet();
           ++label) {
        buf[n] = static_cast<Symbol>(label);
        FUZZ_CHECK(index.Child(n, i, label) ==
                   index.IndexOf(absl::MakeConstSpan(buf, n + 1)));
      }
    }
  }
  FUZZ_CHECK(rows == table.rows());

  absl::StatusOr<CtmTable> binary =
      ParseCtmBinary(SerializeCtmBinary(table), table.name());
  FUZZ_CHECK_OK(binary);
  CheckSame(table, *binary);
  FUZZ_CHECK(binary->provenance().method == table.provenance().method);
  FUZZ_CHECK(binary->provenance().source == table.provenance().source);
  absl::StatusOr<CtmTable> tsv =
      ParseCtmTsv(SerializeCtmTsv(table), table.name(), table.alphabet());
  FUZZ_CHECK_OK(tsv);
  CheckSame(table, *tsv);
}

// Counts that loaded serialize and parse back to the same counts, and the
// table derived from them is the one ParseCtmBinary gives for the bytes.
void CheckCounts(const CtmCounts& counts, absl::string_view bytes,
                 const std::string& name) {
  absl::StatusOr<CtmCounts> again =
      ParseCtmCounts(SerializeCtmCounts(counts), name);
  FUZZ_CHECK_OK(again);
  FUZZ_CHECK(again->counts == counts.counts);
  FUZZ_CHECK(again->halting_weight == counts.halting_weight);
  FUZZ_CHECK(again->too_long_weight == counts.too_long_weight);
  FUZZ_CHECK(again->provenance.sample_ranges ==
             counts.provenance.sample_ranges);
  absl::StatusOr<CtmTable> derived = CtmTable::FromCounts(name, counts);
  absl::StatusOr<CtmTable> parsed = ParseCtmBinary(bytes, name);
  FUZZ_CHECK(derived.ok() == parsed.ok());
  if (derived.ok()) CheckSame(*derived, *parsed);
}

// One input: the entry point below runs it.
void FuzzOne(FuzzInput& in) {
  const uint8_t mode = in.Byte() % 4;
  // Names with and without an alphabet part ("-b<m>-").
  static const char* const kNames[] = {"t",  "ctm-b2-d10", "x_b4.y",
                                       "b9", "ctm-b1-d2",  "tab-b4"};
  const std::string name = kNames[in.Byte() % 6];
  const int alphabet = in.Range(-1, 10);  // 0: infer; some invalid
  std::string contents(in.Rest());
  if (mode == 3) {
    const uint64_t sum = Checksum(contents);
    contents.append(reinterpret_cast<const char*>(&sum), sizeof(sum));
  }
  const bool binary = mode >= 2 || (mode == 1 && contents.size() >= 8 &&
                                    contents.compare(0, 8, "KPLANCTM") == 0);
  if (binary ? BinaryTooLarge(contents) : TsvTooLarge(contents)) return;
  if (binary) {
    absl::StatusOr<CtmCounts> counts = ParseCtmCounts(contents, name);
    if (counts.ok()) CheckCounts(*counts, contents, name);
  }
  absl::StatusOr<CtmTable> table =
      mode == 0   ? ParseCtmTsv(contents, name, alphabet)
      : mode == 1 ? ParseCtmTable(contents, name, alphabet)
                  : ParseCtmBinary(contents, name);
  if (!table.ok()) {
    FUZZ_CHECK(!table.status().message().empty());
    return;
  }
  CheckTable(*table);
}

}  // namespace
}  // namespace kplan::fuzz

KPLAN_FUZZ_ENTRY_POINT(FuzzOne)
