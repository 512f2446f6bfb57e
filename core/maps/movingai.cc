#include "core/maps/movingai.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "core/util/quote.h"

namespace kplan {
namespace {

// Reads `text` line by line without copying or indexing it: the memory a
// parse takes follows the map header (checked against max_cells), not the
// text's size. A line ends at '\n', one '\r' before it is dropped (so "\r\n"
// files read as "\n" ones), and the empty piece after a final '\n' is not a
// line.
class LineReader {
 public:
  explicit LineReader(absl::string_view text) : rest_(text) {}

  // The next line; false at the end of the text.
  bool Next(absl::string_view& line) {
    if (rest_.empty()) return false;
    const size_t end = rest_.find('\n');
    line = rest_.substr(0, end);
    rest_.remove_prefix(end == absl::string_view::npos ? rest_.size()
                                                       : end + 1);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    ++read_;
    return true;
  }

  // The 0-based index of the line Next() returns next.
  size_t next_index() const { return read_; }

  bool OnlyEmptyLinesLeft() const {
    LineReader copy = *this;
    absl::string_view line;
    while (copy.Next(line)) {
      if (!line.empty()) return false;
    }
    return true;
  }

 private:
  absl::string_view rest_;
  size_t read_ = 0;
};

// The space- or tab-separated fields of a line, at most `max` + 1 of them:
// enough to tell "too many" without splitting a long line entirely.
std::vector<absl::string_view> Fields(absl::string_view line, size_t max) {
  std::vector<absl::string_view> fields;
  for (absl::string_view f :
       absl::StrSplit(line, absl::ByAnyChar(" \t"), absl::SkipEmpty())) {
    fields.push_back(f);
    if (fields.size() > max) break;
  }
  return fields;
}

// "map line L: ..." / "scen line L: ..."; `line` is 0-based.
absl::Status LineError(const char* file, size_t line, const std::string& what) {
  return absl::InvalidArgumentError(
      absl::StrFormat("%s line %d: %s", file, line + 1, what));
}

// A line's text for a message, or "end of file" if there was none.
std::string Got(bool read, absl::string_view line) {
  return read ? Quote(line) : std::string("end of file");
}

bool Passable(char c) { return c == '.' || c == 'G' || c == 'S'; }
bool Blocked(char c) { return c == '@' || c == 'O' || c == 'T' || c == 'W'; }

// A header size: a decimal integer in 1..int max (GridMap holds ints).
absl::StatusOr<int> ParseSize(absl::string_view keyword,
                              absl::string_view value, size_t line) {
  int64_t n = 0;
  if (!absl::SimpleAtoi(value, &n) || n < 1 ||
      n > std::numeric_limits<int>::max()) {
    return LineError(
        "map", line,
        absl::StrFormat("%s must be an integer in 1..%d, got %s", keyword,
                        std::numeric_limits<int>::max(), Quote(value)));
  }
  return static_cast<int>(n);
}

// "type octile", then "height H" and "width W" in either order, each once,
// then "map". Leaves `in` at the first row.
absl::Status ParseHeader(LineReader& in, int64_t max_cells,
                         absl::string_view cap_source, GridMap& map) {
  absl::string_view line;
  const bool read = in.Next(line);
  const std::vector<absl::string_view> type =
      read ? Fields(line, 2) : std::vector<absl::string_view>{};
  if (type.size() != 2 || type[0] != "type") {
    return LineError(
        "map", 0,
        absl::StrFormat("expected \"type octile\", got %s", Got(read, line)));
  }
  if (type[1] != "octile") {
    return LineError(
        "map", 0,
        absl::StrFormat("map type must be \"octile\", got %s", Quote(type[1])));
  }
  size_t height_line = 0;  // 0: not seen yet (line 0 is the type)
  size_t width_line = 0;
  while (true) {
    const char* expected = height_line == 0 && width_line == 0
                               ? "\"height H\" or \"width W\""
                           : height_line == 0 ? "\"height H\""
                           : width_line == 0  ? "\"width W\""
                                              : "\"map\"";
    const size_t i = in.next_index();
    if (!in.Next(line)) {
      return LineError(
          "map", i, absl::StrFormat("expected %s, got end of file", expected));
    }
    const std::vector<absl::string_view> f = Fields(line, 2);
    const absl::string_view keyword = f.empty() ? "" : f[0];
    if (keyword == "map" && f.size() == 1 && height_line != 0 &&
        width_line != 0) {
      return absl::OkStatus();
    }
    const bool is_height = keyword == "height";
    if ((!is_height && keyword != "width") || f.size() != 2) {
      return LineError(
          "map", i,
          absl::StrFormat("expected %s, got %s", expected, Quote(line)));
    }
    size_t& seen = is_height ? height_line : width_line;
    if (seen != 0) {
      return LineError("map", i,
                       absl::StrFormat("%s given twice (first on line %d)",
                                       keyword, seen + 1));
    }
    seen = i;
    absl::StatusOr<int> n = ParseSize(keyword, f[1], i);
    if (!n.ok()) return n.status();
    (is_height ? map.height : map.width) = *n;
    if (height_line != 0 && width_line != 0) {
      // Both sizes known: refuse a map too large before reading its rows.
      if (max_cells < 1 || map.width > max_cells / map.height) {
        return LineError(
            "map", i,
            absl::StrFormat(
                "width * height must be <= %d%s, got %d * %d = %d "
                "cells",
                max_cells,
                cap_source.empty() ? std::string()
                                   : absl::StrCat(" (", cap_source, ")"),
                map.width, map.height, int64_t{map.width} * map.height));
      }
    }
  }
}

absl::Status ScenField(size_t line, const char* name, absl::string_view value,
                       int lo, int hi, int& out) {
  if (!absl::SimpleAtoi(value, &out)) {
    return LineError(
        "scen", line,
        absl::StrFormat("%s must be an integer, got %s", name, Quote(value)));
  }
  if (out < lo || out > hi) {
    return LineError(
        "scen", line,
        absl::StrFormat("%s must be in %d..%d, got %d", name, lo, hi, out));
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<GridMap> ParseMovingAiMap(absl::string_view text,
                                         int64_t max_cells,
                                         absl::string_view cap_source) {
  LineReader in(text);
  GridMap map;
  if (absl::Status s = ParseHeader(in, max_cells, cap_source, map); !s.ok())
    return s;
  const size_t width = static_cast<size_t>(map.width);
  for (int y = 1; y <= map.height; ++y) {
    const size_t i = in.next_index();
    // Only empty lines left: the file ends early, rather than a short row.
    if (in.OnlyEmptyLinesLeft()) {
      return LineError("map", i,
                       absl::StrFormat("map has %d rows, header says height %d",
                                       y - 1, map.height));
    }
    absl::string_view row;
    in.Next(row);
    for (size_t x = 0; x < row.size() && x < width; ++x) {
      const char c = row[x];
      if (Blocked(c)) {
        map.obstacles.push_back(Cell{static_cast<int>(x) + 1, y});
      } else if (!Passable(c)) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "map line %d column %d: unknown character %s (0x%02x), expected "
            "one of . G S (passable) or @ O T W (blocked)",
            i + 1, x + 1, Quote(row.substr(x, 1)),
            static_cast<int>(static_cast<unsigned char>(c))));
      }
    }
    if (row.size() != width) {
      return LineError(
          "map", i,
          absl::StrFormat("row %d has %d characters, header says width %d", y,
                          row.size(), map.width));
    }
  }
  while (true) {
    const size_t i = in.next_index();
    absl::string_view line;
    if (!in.Next(line)) break;
    if (!line.empty()) {
      return LineError(
          "map", i,
          absl::StrFormat("expected only empty lines after the %d rows of the "
                          "map, got %s",
                          map.height, Quote(line)));
    }
  }
  return map;
}

absl::StatusOr<std::vector<Scenario>> ParseMovingAiScenarios(
    absl::string_view text) {
  LineReader in(text);
  absl::string_view line;
  const bool read = in.Next(line);
  const std::vector<absl::string_view> version =
      read ? Fields(line, 2) : std::vector<absl::string_view>{};
  if (version.size() != 2 || version[0] != "version" ||
      (version[1] != "1" && version[1] != "1.0" && version[1] != "1.00")) {
    return LineError("scen", 0,
                     absl::StrFormat("expected \"version 1\" (or \"version "
                                     "1.0\"), got %s",
                                     Got(read, line)));
  }
  constexpr int kMax = std::numeric_limits<int>::max();
  std::vector<Scenario> out;
  while (true) {
    const size_t i = in.next_index();
    if (!in.Next(line)) break;
    const std::vector<absl::string_view> f = Fields(line, 9);
    if (f.empty()) continue;  // an empty (or blank) line
    if (f.size() != 9) {
      return LineError(
          "scen", i,
          absl::StrFormat(
              "expected 9 fields (bucket, map, map width, map "
              "height, start x, start y, goal x, goal y, optimal "
              "length), got %s",
              f.size() > 9 ? std::string("more") : absl::StrCat(f.size())));
    }
    Scenario s;
    s.line = static_cast<int>(i + 1);
    s.map_name = std::string(f[1]);
    int sx = 0, sy = 0, gx = 0, gy = 0;
    absl::Status st = ScenField(i, "bucket", f[0], 0, kMax, s.bucket);
    if (st.ok()) st = ScenField(i, "map width", f[2], 1, kMax, s.map_width);
    if (st.ok()) st = ScenField(i, "map height", f[3], 1, kMax, s.map_height);
    // 0-based in the file: x in 0..width-1, y in 0..height-1.
    if (st.ok()) st = ScenField(i, "start x", f[4], 0, s.map_width - 1, sx);
    if (st.ok()) st = ScenField(i, "start y", f[5], 0, s.map_height - 1, sy);
    if (st.ok()) st = ScenField(i, "goal x", f[6], 0, s.map_width - 1, gx);
    if (st.ok()) st = ScenField(i, "goal y", f[7], 0, s.map_height - 1, gy);
    if (!st.ok()) return st;
    if (!absl::SimpleAtod(f[8], &s.optimal_length) ||
        !std::isfinite(s.optimal_length) || s.optimal_length < 0) {
      return LineError("scen", i,
                       absl::StrFormat("optimal length must be a finite "
                                       "number >= 0, got %s",
                                       Quote(f[8])));
    }
    s.start = Cell{sx + 1, sy + 1};
    s.goal = Cell{gx + 1, gy + 1};
    out.push_back(std::move(s));
  }
  return out;
}

std::string FormatMovingAiMap(const GridMap& map) {
  const size_t width = map.width > 0 ? static_cast<size_t>(map.width) : 0;
  const size_t height = map.height > 0 ? static_cast<size_t>(map.height) : 0;
  std::string rows(height * (width + 1), '.');
  for (size_t y = 0; y < height; ++y) rows[y * (width + 1) + width] = '\n';
  for (const Cell c : map.obstacles) {
    if (c.x < 1 || c.x > map.width || c.y < 1 || c.y > map.height) continue;
    rows[static_cast<size_t>(c.y - 1) * (width + 1) + (c.x - 1)] = '@';
  }
  return absl::StrFormat("type octile\nheight %d\nwidth %d\nmap\n%s",
                         map.height, map.width, rows);
}

}  // namespace kplan
