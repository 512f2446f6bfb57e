#include "core/complexity/ctm_table_io.h"

#include <fcntl.h>
#include <unistd.h>

#include <bit>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>

#include "absl/status/status.h"
#include "absl/strings/charconv.h"
#include "absl/strings/escaping.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "core/util/read_file.h"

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
//
// Version 2 (counts), the same up to the sources, then
//   u32      mirrored (0 or 1)
//   u32+     sample range count r, then r x (u64 seed, begin, end)
//   u64      halting_weight, too_long_weight
//   for n = 1..L: u64 class count (= NormalizedIndex::Size(n)), u64 nonzero
//            classes z, then z x (varint index gap, varint count): the gap is
//            the index minus the previous nonzero index (the first: minus -1)
//   u64      checksum as in version 1
// Counts files are sparse: most classes of length 12 are never produced.
constexpr char kMagic[8] = {'K', 'P', 'L', 'A', 'N', 'C', 'T', 'M'};
constexpr uint32_t kValuesVersion = 1;
constexpr uint32_t kCountsVersion = 2;
// Bounds on what a header may claim, so a corrupt file is refused before
// it costs memory.
constexpr uint32_t kMaxSampleRanges = 1 << 20;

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
  void PutVarint(uint64_t v) {
    while (v >= 0x80) {
      out_.push_back(static_cast<char>((v & 0x7F) | 0x80));
      v >>= 7;
    }
    out_.push_back(static_cast<char>(v));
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
  bool GetVarint(uint64_t* v) {
    uint64_t result = 0;
    for (int shift = 0; shift < 64 && pos_ < in_.size(); shift += 7) {
      const uint8_t byte = static_cast<uint8_t>(in_[pos_++]);
      result |= static_cast<uint64_t>(byte & 0x7F) << shift;
      if ((byte & 0x80) == 0) {
        *v = result;
        return true;
      }
    }
    return false;
  }
  size_t pos() const { return pos_; }
  bool done() const { return pos_ == in_.size(); }

 private:
  absl::string_view in_;
  size_t pos_ = 0;
};

// "kplan-b4-d12" or "ctm-b4-d12" -> 4; 0 if the name has no "b<digit>" part.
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

// Temporary file next to the target, written and fsynced before the rename,
// so a reader sees the old file or the new one, never a torn one, even if
// the machine stops (checkpoints rely on it).
absl::Status WriteFileAtomically(absl::string_view data,
                                 const std::string& path) {
  const std::string tmp = absl::StrCat(path, ".tmp");
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) {
    return absl::PermissionDeniedError(
        absl::StrCat("cannot write ", tmp, ": ", std::strerror(errno)));
  }
  size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = ::write(fd, data.data() + done, data.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      return absl::DataLossError(
          absl::StrCat("cannot write ", tmp, ": ", std::strerror(err)));
    }
    done += static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    return absl::DataLossError(
        absl::StrCat("cannot write ", tmp, ": ", std::strerror(err)));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    return absl::DataLossError(absl::StrCat("cannot rename ", tmp, " to ", path,
                                            ": ", std::strerror(err)));
  }
  return absl::OkStatus();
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

namespace {

void PutHeader(Writer& w, uint32_t version, int alphabet, int max_length,
               const CtmProvenance& p) {
  w.PutBytes(kMagic, sizeof(kMagic));
  w.Put(version);
  w.Put(static_cast<uint32_t>(alphabet));
  w.Put(static_cast<uint32_t>(max_length));
  w.Put(static_cast<uint32_t>(p.states));
  w.Put(static_cast<uint32_t>(p.symbols));
  w.Put(p.samples);
  w.Put(p.halting);
  w.Put(p.step_limit);
  w.Put(p.seed);
  w.PutString(p.method);
  w.PutString(p.source);
}

struct Header {
  uint32_t version = 0;
  std::shared_ptr<const NormalizedIndex> index;
  CtmProvenance provenance;
};

absl::Status Corrupt(absl::string_view name, absl::string_view what) {
  return absl::DataLossError(
      absl::StrCat(name, ": corrupt binary CTM table (", what, ")"));
}

// Checks magic and checksum and reads the common header; `r` is left at the
// first byte after it (the checksum excluded from r's view).
absl::StatusOr<Header> ReadHeader(absl::string_view contents,
                                  absl::string_view name, Reader& r) {
  if (contents.size() < sizeof(kMagic) + 8 ||
      std::memcmp(contents.data(), kMagic, sizeof(kMagic)) != 0) {
    return Corrupt(name, "bad magic");
  }
  uint64_t stored;
  std::memcpy(&stored, contents.data() + contents.size() - 8, 8);
  if (Checksum(contents.substr(0, contents.size() - 8)) != stored) {
    return Corrupt(name, "checksum mismatch");
  }
  r = Reader(contents.substr(0, contents.size() - 8));
  char magic[8];
  uint32_t alphabet, max_length, states, symbols;
  Header h;
  CtmProvenance& p = h.provenance;
  if (!r.GetBytes(magic, 8) || !r.Get(&h.version)) {
    return Corrupt(name, "header");
  }
  if (h.version != kValuesVersion && h.version != kCountsVersion) {
    return absl::FailedPreconditionError(absl::StrFormat(
        "%s: binary CTM table version %d is not supported (this build reads "
        "versions %d and %d)",
        name, h.version, kValuesVersion, kCountsVersion));
  }
  if (!r.Get(&alphabet) || !r.Get(&max_length) || !r.Get(&states) ||
      !r.Get(&symbols) || !r.Get(&p.samples) || !r.Get(&p.halting) ||
      !r.Get(&p.step_limit) || !r.Get(&p.seed) ||
      !r.GetString(&p.method, 1 << 10) || !r.GetString(&p.source, 1 << 16)) {
    return Corrupt(name, "header");
  }
  p.states = static_cast<int>(states);
  p.symbols = static_cast<int>(symbols);
  absl::StatusOr<NormalizedIndex> created = NormalizedIndex::Create(
      static_cast<int>(std::min<uint32_t>(alphabet, 1000)),
      static_cast<int>(std::min<uint32_t>(max_length, 1000)));
  if (!created.ok()) return Corrupt(name, created.status().message());
  h.index = std::make_shared<const NormalizedIndex>(*std::move(created));
  return h;
}

// The version-2 part after the common header.
absl::StatusOr<CtmCounts> ReadCounts(Header h, absl::string_view name,
                                     Reader& r) {
  CtmCounts c;
  c.index = std::move(h.index);
  c.provenance = std::move(h.provenance);
  CtmProvenance& p = c.provenance;
  uint32_t mirrored, ranges;
  if (!r.Get(&mirrored) || mirrored > 1 || !r.Get(&ranges) ||
      ranges > kMaxSampleRanges) {
    return Corrupt(name, "sample ranges");
  }
  p.mirrored = mirrored == 1;
  for (uint32_t i = 0; i < ranges; ++i) {
    CtmSampleRange range;
    if (!r.Get(&range.seed) || !r.Get(&range.begin) || !r.Get(&range.end) ||
        range.begin >= range.end) {
      return Corrupt(name, "sample ranges");
    }
    p.sample_ranges.push_back(range);
  }
  if (!r.Get(&c.halting_weight) || !r.Get(&c.too_long_weight) ||
      c.too_long_weight > c.halting_weight) {
    return Corrupt(name, "weights");
  }
  // Recorded weight can never exceed the halting weight, which bounds every
  // count and keeps the sum from overflowing.
  uint64_t recorded = c.too_long_weight;
  c.counts.resize(c.index->max_length());
  for (int n = 1; n <= c.index->max_length(); ++n) {
    uint64_t size, nonzero;
    if (!r.Get(&size) || size != c.index->Size(n) || !r.Get(&nonzero) ||
        nonzero > size) {
      return Corrupt(name, "class count");
    }
    std::vector<uint64_t>& row = c.counts[n - 1];
    row.assign(size, 0);
    uint64_t next = 0;  // smallest index the next entry may take
    for (uint64_t k = 0; k < nonzero; ++k) {
      uint64_t gap, count;
      if (!r.GetVarint(&gap) || !r.GetVarint(&count) || count == 0 ||
          gap >= size - next || count > c.halting_weight - recorded) {
        return Corrupt(name, "counts");
      }
      row[next + gap] = count;
      next += gap + 1;
      recorded += count;
    }
  }
  if (!r.done()) return Corrupt(name, "trailing bytes");
  return c;
}

}  // namespace

std::string SerializeCtmBinary(const CtmTable& table) {
  Writer w;
  PutHeader(w, kValuesVersion, table.alphabet(), table.max_length(),
            table.provenance());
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

std::string SerializeCtmCounts(const CtmCounts& c) {
  Writer w;
  const CtmProvenance& p = c.provenance;
  PutHeader(w, kCountsVersion, c.alphabet(), c.max_length(), p);
  w.Put(static_cast<uint32_t>(p.mirrored ? 1 : 0));
  w.Put(static_cast<uint32_t>(p.sample_ranges.size()));
  for (const CtmSampleRange& range : p.sample_ranges) {
    w.Put(range.seed);
    w.Put(range.begin);
    w.Put(range.end);
  }
  w.Put(c.halting_weight);
  w.Put(c.too_long_weight);
  for (int n = 1; n <= c.max_length(); ++n) {
    const std::vector<uint64_t>& row = c.counts[n - 1];
    uint64_t nonzero = 0;
    for (uint64_t v : row) nonzero += v != 0;
    w.Put(static_cast<uint64_t>(row.size()));
    w.Put(nonzero);
    uint64_t next = 0;
    for (uint64_t i = 0; i < row.size(); ++i) {
      if (row[i] == 0) continue;
      w.PutVarint(i - next);
      w.PutVarint(row[i]);
      next = i + 1;
    }
  }
  w.Put(Checksum(w.out()));
  return std::move(w.out());
}

absl::StatusOr<CtmCounts> ParseCtmCounts(absl::string_view contents,
                                         absl::string_view name) {
  const absl::Status values_only = absl::FailedPreconditionError(absl::StrCat(
      name,
      " stores CTM values only (a published table, a TSV file or a version-1 "
      "binary table), not the counts they came from, so it cannot be merged "
      "or extended"));
  if (contents.size() < sizeof(kMagic) ||
      std::memcmp(contents.data(), kMagic, sizeof(kMagic)) != 0) {
    return values_only;
  }
  Reader r(contents);
  absl::StatusOr<Header> h = ReadHeader(contents, name, r);
  if (!h.ok()) return h.status();
  if (h->version != kCountsVersion) return values_only;
  return ReadCounts(*std::move(h), name, r);
}

absl::StatusOr<CtmTable> ParseCtmBinary(absl::string_view contents,
                                        std::string name) {
  Reader r(contents);
  absl::StatusOr<Header> h = ReadHeader(contents, name, r);
  if (!h.ok()) return h.status();
  if (h->version == kCountsVersion) {
    absl::StatusOr<CtmCounts> counts = ReadCounts(*std::move(h), name, r);
    if (!counts.ok()) return counts.status();
    return CtmTable::FromCounts(std::move(name), *counts);
  }
  std::vector<std::vector<double>> values(h->index->max_length());
  for (int n = 1; n <= h->index->max_length(); ++n) {
    uint64_t count;
    if (!r.Get(&count) || count != h->index->Size(n)) {
      return Corrupt(name, "row count");
    }
    values[n - 1].resize(count);
    if (!r.GetBytes(values[n - 1].data(), count * sizeof(double))) {
      return Corrupt(name, "truncated values");
    }
  }
  return CtmTable::FromValues(std::move(name), std::move(h->index),
                              std::move(values), std::move(h->provenance));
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
  absl::StatusOr<std::string> contents =
      ReadFileBounded(path, kMaxInputFileBytes);
  if (!contents.ok()) return contents.status();
  return ParseCtmTable(*contents, CtmTableNameFromPath(path), tsv_alphabet);
}

absl::StatusOr<CtmCounts> LoadCtmCounts(const std::string& path) {
  absl::StatusOr<std::string> contents =
      ReadFileBounded(path, kMaxInputFileBytes);
  if (!contents.ok()) return contents.status();
  return ParseCtmCounts(*contents, path);
}

absl::Status WriteCtmTable(const CtmTable& table, const std::string& path) {
  const bool tsv = absl::EndsWith(path, ".tsv");
  return WriteFileAtomically(
      tsv ? SerializeCtmTsv(table) : SerializeCtmBinary(table), path);
}

absl::Status WriteCtmCounts(const CtmCounts& counts, const std::string& path) {
  return WriteFileAtomically(SerializeCtmCounts(counts), path);
}

}  // namespace kplan
