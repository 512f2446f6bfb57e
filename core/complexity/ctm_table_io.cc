#include "core/complexity/ctm_table_io.h"

#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include "absl/status/status.h"
#include "absl/strings/charconv.h"
#include "absl/strings/escaping.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"

namespace kplan {
namespace {

static_assert(std::endian::native == std::endian::little,
              "the binary table format is little-endian");

// Binary layout (version 1), all integers little-endian:
//   char[8]  magic "KPLANCTM"
//   u32      version (1)
//   u32      alphabet m
//   u32      max_length L
//   u32      provenance.states, provenance.symbols
//   u64      provenance.samples, .halting, .step_limit, .seed
//   u32+str  provenance.method, provenance.source (length-prefixed)
//   for n = 1..L: u64 count (= NormalizedIndex::Size(n)), count x f64
//            (CTM bits in lexicographic order of normalized strings; NaN for
//            strings absent from the source)
//   u64      checksum: FNV-1a over the 8-byte words of everything above
//            (zero-padded to a multiple of 8)
constexpr char kMagic[8] = {'K', 'P', 'L', 'A', 'N', 'C', 'T', 'M'};
constexpr uint32_t kVersion = 1;

uint64_t Checksum(absl::string_view data) {
  uint64_t h = 0xcbf29ce484222325ULL;
  size_t i = 0;
  for (; i + 8 <= data.size(); i += 8) {
    uint64_t w;
    std::memcpy(&w, data.data() + i, 8);
    h = (h ^ w) * 0x100000001b3ULL;
  }
  if (i < data.size()) {
    uint64_t w = 0;
    std::memcpy(&w, data.data() + i, data.size() - i);
    h = (h ^ w) * 0x100000001b3ULL;
  }
  return h;
}

class Writer {
 public:
  template <typename T>
  void Put(T v) {
    out_.append(reinterpret_cast<const char*>(&v), sizeof(v));
  }
  void PutString(absl::string_view s) {
    Put(static_cast<uint32_t>(s.size()));
    out_.append(s.data(), s.size());
  }
  void PutBytes(const void* p, size_t n) {
    out_.append(static_cast<const char*>(p), n);
  }
  std::string& out() { return out_; }

 private:
  std::string out_;
};

class Reader {
 public:
  explicit Reader(absl::string_view in) : in_(in) {}
  template <typename T>
  bool Get(T* v) {
    if (in_.size() - pos_ < sizeof(T)) return false;
    std::memcpy(v, in_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return true;
  }
  bool GetString(std::string* s, uint32_t max_size) {
    uint32_t n;
    if (!Get(&n) || n > max_size || in_.size() - pos_ < n) return false;
    s->assign(in_.data() + pos_, n);
    pos_ += n;
    return true;
  }
  bool GetBytes(void* p, size_t n) {
    if (in_.size() - pos_ < n) return false;
    std::memcpy(p, in_.data() + pos_, n);
    pos_ += n;
    return true;
  }
  size_t pos() const { return pos_; }

 private:
  absl::string_view in_;
  size_t pos_ = 0;
};

// "ctm-b4-d12" -> 4; 0 if the name has no "b<digit>" part.
int AlphabetFromName(absl::string_view name) {
  for (absl::string_view part : absl::StrSplit(name, absl::ByAnyChar("-_."))) {
    if (part.size() == 2 && part[0] == 'b' && part[1] >= '2' &&
        part[1] <= '9') {
      return part[1] - '0';
    }
  }
  return 0;
}

// OK iff `s` is a normalized string over `alphabet` symbols.
bool IsNormalized(absl::string_view s, int alphabet) {
  int next = 0;
  for (char c : s) {
    const int d = c - '0';
    if (d < 0 || d > next || d >= alphabet) return false;
    if (d == next) ++next;
  }
  return true;
}

// `s` with line breaks turned into spaces: TSV comment text must stay on
// its '#' line, or a provenance text with a newline (a binary table's source
// is free text) would end the comment and be read back as table rows.
std::string OneLine(absl::string_view s) {
  std::string out(s);
  for (char& c : out) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return out;
}

absl::StatusOr<std::string> ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat("cannot open ", path));
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return absl::DataLossError(absl::StrCat("cannot read ", path));
  return std::move(ss).str();
}

}  // namespace

std::string CtmTableNameFromPath(absl::string_view path) {
  const size_t slash = path.find_last_of('/');
  absl::string_view base =
      slash == absl::string_view::npos ? path : path.substr(slash + 1);
  const size_t dot = base.find_last_of('.');
  if (dot != absl::string_view::npos && dot > 0) base = base.substr(0, dot);
  return std::string(base);
}

absl::StatusOr<CtmTable> ParseCtmTsv(absl::string_view contents,
                                     std::string name, int alphabet) {
  struct Row {
    absl::string_view string;
    double bits;
  };
  std::vector<Row> rows;
  std::string source;
  int max_length = 0, max_digit = 0, line_no = 0;
  for (absl::string_view line : absl::StrSplit(contents, '\n')) {
    ++line_no;
    line = absl::StripSuffix(line, "\r");
    if (line.empty()) continue;
    if (line[0] == '#') {
      if (source.empty()) {
        source = std::string(absl::StripLeadingAsciiWhitespace(line.substr(1)));
      }
      continue;
    }
    const size_t tab = line.find('\t');
    if (tab == absl::string_view::npos || tab == 0) {
      return absl::InvalidArgumentError(
          absl::StrFormat("%s:%d: expected \"string<TAB>bits\", got \"%s\"",
                          name, line_no, absl::CHexEscape(line.substr(0, 40))));
    }
    Row row{line.substr(0, tab), 0};
    absl::string_view bits = line.substr(tab + 1);
    auto [ptr, ec] =
        absl::from_chars(bits.data(), bits.data() + bits.size(), row.bits);
    if (ec != std::errc() || ptr != bits.data() + bits.size()) {
      return absl::InvalidArgumentError(
          absl::StrFormat("%s:%d: value \"%s\" is not a number", name, line_no,
                          absl::CHexEscape(bits.substr(0, 40))));
    }
    for (char c : row.string) {
      if (c < '0' || c > '9') {
        return absl::InvalidArgumentError(absl::StrFormat(
            "%s:%d: string \"%s\" is not a digit string", name, line_no,
            absl::CHexEscape(row.string.substr(0, 40))));
      }
      max_digit = std::max(max_digit, c - '0');
    }
    max_length = std::max(max_length, static_cast<int>(row.string.size()));
    rows.push_back(row);
  }
  if (rows.empty()) {
    return absl::InvalidArgumentError(absl::StrCat(name, ": no table rows"));
  }
  if (alphabet == 0) alphabet = AlphabetFromName(name);
  if (alphabet == 0) alphabet = max_digit + 1;
  if (max_digit >= alphabet) {
    return absl::InvalidArgumentError(
        absl::StrFormat("%s: digit %d is outside the alphabet 0..%d", name,
                        max_digit, alphabet - 1));
  }
  absl::StatusOr<NormalizedIndex> created =
      NormalizedIndex::Create(alphabet, max_length);
  if (!created.ok()) {
    return absl::InvalidArgumentError(
        absl::StrCat(name, ": ", created.status().message()));
  }
  // FromValues needs every length; checking it here, before the dense
  // arrays exist, keeps a few bytes of input (one long row) from costing
  // millions of doubles before being refused.
  std::vector<bool> has_length(max_length + 1, false);
  for (const Row& row : rows) has_length[row.string.size()] = true;
  for (int n = 1; n <= max_length; ++n) {
    if (!has_length[n]) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "table %s: no string of length %d; every length 1..%d needs values",
          name, n, max_length));
    }
  }
  auto index = std::make_shared<const NormalizedIndex>(*std::move(created));
  std::vector<std::vector<double>> values(max_length);
  for (int n = 1; n <= max_length; ++n) {
    values[n - 1].assign(index->Size(n),
                         std::numeric_limits<double>::quiet_NaN());
  }
  Symbol buf[NormalizedIndex::kMaxLength];
  for (const Row& row : rows) {
    if (!IsNormalized(row.string, alphabet)) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "%s: string \"%s\" is not normalized (symbols must first appear in "
          "order 0, 1, 2, ...)",
          name, row.string));
    }
    for (size_t i = 0; i < row.string.size(); ++i) buf[i] = row.string[i] - '0';
    double& slot =
        values[row.string.size() - 1]
              [index->IndexOf(absl::MakeConstSpan(buf, row.string.size()))];
    if (!std::isnan(slot)) {
      return absl::InvalidArgumentError(
          absl::StrFormat("%s: string \"%s\" appears twice", name, row.string));
    }
    slot = row.bits;
  }
  CtmProvenance provenance;
  provenance.method = "published";
  provenance.source = source;
  return CtmTable::FromValues(std::move(name), std::move(index),
                              std::move(values), std::move(provenance));
}

std::string SerializeCtmBinary(const CtmTable& table) {
  Writer w;
  w.PutBytes(kMagic, sizeof(kMagic));
  w.Put(kVersion);
  w.Put(static_cast<uint32_t>(table.alphabet()));
  w.Put(static_cast<uint32_t>(table.max_length()));
  const CtmProvenance& p = table.provenance();
  w.Put(static_cast<uint32_t>(p.states));
  w.Put(static_cast<uint32_t>(p.symbols));
  w.Put(p.samples);
  w.Put(p.halting);
  w.Put(p.step_limit);
  w.Put(p.seed);
  w.PutString(p.method);
  w.PutString(p.source);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int n = 1; n <= table.max_length(); ++n) {
    const uint32_t size = table.index().Size(n);
    w.Put(static_cast<uint64_t>(size));
    for (uint32_t i = 0; i < size; ++i) {
      w.Put(table.Present(n, i) ? table.ValueAt(n, i) : nan);
    }
  }
  w.Put(Checksum(w.out()));
  return std::move(w.out());
}

absl::StatusOr<CtmTable> ParseCtmBinary(absl::string_view contents,
                                        std::string name) {
  auto corrupt = [&](absl::string_view what) {
    return absl::DataLossError(
        absl::StrCat(name, ": corrupt binary CTM table (", what, ")"));
  };
  if (contents.size() < sizeof(kMagic) + 8 ||
      std::memcmp(contents.data(), kMagic, sizeof(kMagic)) != 0) {
    return corrupt("bad magic");
  }
  uint64_t stored;
  std::memcpy(&stored, contents.data() + contents.size() - 8, 8);
  if (Checksum(contents.substr(0, contents.size() - 8)) != stored) {
    return corrupt("checksum mismatch");
  }
  Reader r(contents.substr(0, contents.size() - 8));
  char magic[8];
  uint32_t version, alphabet, max_length, states, symbols;
  CtmProvenance p;
  if (!r.GetBytes(magic, 8) || !r.Get(&version)) return corrupt("header");
  if (version != kVersion) {
    return absl::FailedPreconditionError(absl::StrFormat(
        "%s: binary CTM table version %d is not supported (this build reads "
        "version %d)",
        name, version, kVersion));
  }
  if (!r.Get(&alphabet) || !r.Get(&max_length) || !r.Get(&states) ||
      !r.Get(&symbols) || !r.Get(&p.samples) || !r.Get(&p.halting) ||
      !r.Get(&p.step_limit) || !r.Get(&p.seed) ||
      !r.GetString(&p.method, 1 << 10) || !r.GetString(&p.source, 1 << 16)) {
    return corrupt("header");
  }
  p.states = static_cast<int>(states);
  p.symbols = static_cast<int>(symbols);
  absl::StatusOr<NormalizedIndex> created = NormalizedIndex::Create(
      static_cast<int>(std::min<uint32_t>(alphabet, 1000)),
      static_cast<int>(std::min<uint32_t>(max_length, 1000)));
  if (!created.ok()) return corrupt(created.status().message());
  auto index = std::make_shared<const NormalizedIndex>(*std::move(created));
  std::vector<std::vector<double>> values(max_length);
  for (uint32_t n = 1; n <= max_length; ++n) {
    uint64_t count;
    if (!r.Get(&count) || count != index->Size(n)) return corrupt("row count");
    values[n - 1].resize(count);
    if (!r.GetBytes(values[n - 1].data(), count * sizeof(double))) {
      return corrupt("truncated values");
    }
  }
  return CtmTable::FromValues(std::move(name), std::move(index),
                              std::move(values), std::move(p));
}

std::string SerializeCtmTsv(const CtmTable& table) {
  const CtmProvenance& p = table.provenance();
  std::string out = absl::StrFormat(
      "# %s: CTM values (bits) of normalized strings, alphabet %d, lengths "
      "1..%d\n# method=%s states=%d symbols=%d samples=%d halting=%d "
      "step_limit=%d seed=%d\n",
      OneLine(table.name()), table.alphabet(), table.max_length(),
      OneLine(p.method), p.states, p.symbols, p.samples, p.halting,
      p.step_limit, p.seed);
  if (!p.source.empty()) {
    absl::StrAppend(&out, "# source: ", OneLine(p.source), "\n");
  }
  Symbol buf[NormalizedIndex::kMaxLength];
  for (int n = 1; n <= table.max_length(); ++n) {
    for (uint32_t i = 0; i < table.index().Size(n); ++i) {
      if (!table.Present(n, i)) continue;
      table.index().StringAt(n, i, buf);
      absl::StrAppend(&out, FormatDigits(absl::MakeConstSpan(buf, n)), "\t",
                      absl::StrFormat("%.17g", table.ValueAt(n, i)), "\n");
    }
  }
  return out;
}

absl::StatusOr<CtmTable> ParseCtmTable(absl::string_view contents,
                                       std::string name, int tsv_alphabet) {
  if (contents.size() >= sizeof(kMagic) &&
      std::memcmp(contents.data(), kMagic, sizeof(kMagic)) == 0) {
    return ParseCtmBinary(contents, std::move(name));
  }
  return ParseCtmTsv(contents, std::move(name), tsv_alphabet);
}

absl::StatusOr<CtmTable> LoadCtmTable(const std::string& path,
                                      int tsv_alphabet) {
  absl::StatusOr<std::string> contents = ReadFile(path);
  if (!contents.ok()) return contents.status();
  return ParseCtmTable(*contents, CtmTableNameFromPath(path), tsv_alphabet);
}

absl::Status WriteCtmTable(const CtmTable& table, const std::string& path) {
  const bool tsv = absl::EndsWith(path, ".tsv");
  const std::string data =
      tsv ? SerializeCtmTsv(table) : SerializeCtmBinary(table);
  const std::string tmp = absl::StrCat(path, ".tmp");
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return absl::PermissionDeniedError("cannot write " + tmp);
    out.write(data.data(), static_cast<std::streamsize>(data.size()));
    out.close();
    if (!out) return absl::DataLossError("cannot write " + tmp);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    return absl::DataLossError(
        absl::StrCat("cannot rename ", tmp, " to ", path));
  }
  return absl::OkStatus();
}

}  // namespace kplan
