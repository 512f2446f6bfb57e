#include "client/render.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "core/maps/movingai.h"
#include "proto/cell_mapping.h"

namespace kplan::client {
namespace {

// Room outline, obstacles and goals of one panel at (x0, y0), `cell` px.
void DrawRoom(const v1::GridWorld& g, double x0, double y0, double cell,
              std::string* svg) {
  absl::StrAppendFormat(
      svg,
      "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" "
      "fill=\"none\" stroke=\"#444\" stroke-width=\"1\"/>\n",
      x0, y0, cell * g.width(), cell * g.height());
  for (const v1::Cell& c : BlockedCells(g)) {
    absl::StrAppendFormat(svg,
                          "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" "
                          "height=\"%.1f\" fill=\"#222\"/>\n",
                          x0 + cell * (c.x() - 1), y0 + cell * (c.y() - 1),
                          cell, cell);
  }
  for (const v1::Cell& c : g.goals()) {
    absl::StrAppendFormat(svg,
                          "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" "
                          "height=\"%.1f\" fill=\"#e8b400\"/>\n",
                          x0 + cell * (c.x() - 1), y0 + cell * (c.y() - 1),
                          cell, cell);
  }
}

void DrawPath(const Path& path, double x0, double y0, double cell,
              const std::string& colour, std::string* svg) {
  if (path.empty()) return;
  std::vector<std::string> points;
  for (const v1::Cell& c : path) {
    points.push_back(absl::StrFormat("%.1f,%.1f", x0 + cell * (c.x() - 0.5),
                                     y0 + cell * (c.y() - 0.5)));
  }
  absl::StrAppendFormat(svg,
                        "<polyline points=\"%s\" fill=\"none\" stroke=\"%s\" "
                        "stroke-width=\"%.1f\" stroke-linejoin=\"round\"/>\n",
                        absl::StrJoin(points, " "), colour,
                        std::max(1.0, cell / 3));
  absl::StrAppendFormat(svg,
                        "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"%.1f\" "
                        "fill=\"%s\"/>\n",
                        x0 + cell * (path[0].x() - 0.5),
                        y0 + cell * (path[0].y() - 0.5),
                        std::max(2.0, cell / 2), colour);
}

}  // namespace

std::vector<v1::Cell> BlockedCells(const v1::GridWorld& g) {
  std::vector<v1::Cell> out(g.obstacles().begin(), g.obstacles().end());
  if (g.map().empty()) return out;
  absl::StatusOr<GridMap> map = ParseMovingAiMap(g.map(), int64_t{1} << 40);
  if (!map.ok()) return out;
  for (const Cell& c : map->obstacles) out.push_back(ToProto(c));
  return out;
}

std::string SvgMap(const v1::GridWorld& g, const std::vector<Path>& paths,
                   const std::vector<std::string>& titles,
                   const Path& reference, const std::string& reference_title) {
  static constexpr const char* kColours[] = {"#1f5fbf", "#d0312d", "#2e8b57",
                                             "#8a2be2", "#ff8c00", "#008b8b"};
  const int side = std::max({g.width(), g.height(), 1});
  const double size = 720, cell = size / side, pad = 24;
  const int entries = static_cast<int>(paths.size()) + !reference.empty();
  const double legend = 16.0 * entries + 8;
  std::string svg = absl::StrFormat(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" "
      "height=\"%.0f\" font-family=\"sans-serif\" font-size=\"12\">\n"
      "<rect width=\"100%%\" height=\"100%%\" fill=\"white\"/>\n",
      cell * g.width() + 2 * pad, cell * g.height() + 2 * pad + legend);
  absl::StrAppendFormat(
      &svg,
      "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" "
      "fill=\"none\" stroke=\"#444\" stroke-width=\"1\"/>\n",
      pad, pad, cell * g.width(), cell * g.height());
  // Runs of blocked cells per row: a 512 x 512 map stays a small file.
  std::vector<std::vector<bool>> blocked(
      std::max(g.height(), 0), std::vector<bool>(std::max(g.width(), 0)));
  for (const v1::Cell& c : BlockedCells(g)) {
    if (c.x() >= 1 && c.x() <= g.width() && c.y() >= 1 && c.y() <= g.height()) {
      blocked[c.y() - 1][c.x() - 1] = true;
    }
  }
  for (int y = 0; y < g.height(); ++y) {
    for (int x = 0; x < g.width();) {
      if (!blocked[y][x]) {
        ++x;
        continue;
      }
      int end = x;
      while (end < g.width() && blocked[y][end]) ++end;
      absl::StrAppendFormat(&svg,
                            "<rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" "
                            "height=\"%.2f\" fill=\"#333\"/>\n",
                            pad + cell * x, pad + cell * y, cell * (end - x),
                            cell);
      x = end;
    }
  }
  for (const v1::Cell& c : g.goals()) {
    absl::StrAppendFormat(&svg,
                          "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"%.1f\" "
                          "fill=\"#e8b400\"/>\n",
                          pad + cell * (c.x() - 0.5),
                          pad + cell * (c.y() - 0.5), std::max(3.0, cell));
  }
  auto polyline = [&](const Path& path, const std::string& colour,
                      const char* dash) {
    std::vector<std::string> points;
    for (const v1::Cell& c : path) {
      points.push_back(absl::StrFormat("%.1f,%.1f", pad + cell * (c.x() - 0.5),
                                       pad + cell * (c.y() - 0.5)));
    }
    absl::StrAppendFormat(&svg,
                          "<polyline points=\"%s\" fill=\"none\" stroke=\"%s\" "
                          "stroke-width=\"%.1f\" stroke-linejoin=\"round\" "
                          "stroke-dasharray=\"%s\" opacity=\"0.85\"/>\n",
                          absl::StrJoin(points, " "), colour,
                          std::clamp(cell / 2, 1.5, 4.0), dash);
  };
  double ly = pad + cell * g.height() + 18;
  auto legend_entry = [&](const std::string& colour, const char* dash,
                          const std::string& title) {
    absl::StrAppendFormat(
        &svg,
        "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" "
        "stroke=\"%s\" stroke-width=\"3\" stroke-dasharray=\"%s\"/>"
        "<text x=\"%.1f\" y=\"%.1f\">%s</text>\n",
        pad, ly - 4, pad + 24, ly - 4, colour, dash, pad + 30, ly, title);
    ly += 16;
  };
  if (!reference.empty()) {
    polyline(reference, "#777", "6 4");
    legend_entry("#777", "6 4", reference_title);
  }
  for (size_t i = 0; i < paths.size(); ++i) {
    const std::string colour = kColours[i % std::size(kColours)];
    polyline(paths[i], colour, "none");
    legend_entry(colour, "none",
                 i < titles.size() ? titles[i] : absl::StrCat(i + 1));
  }
  if (!paths.empty() && !paths[0].empty()) {
    absl::StrAppendFormat(&svg,
                          "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"%.1f\" "
                          "fill=\"#1f5fbf\"/>\n",
                          pad + cell * (paths[0][0].x() - 0.5),
                          pad + cell * (paths[0][0].y() - 0.5),
                          std::max(3.0, cell));
  }
  return svg + "</svg>\n";
}

std::string AsciiRoom(const v1::GridWorld& g, const Path& path) {
  std::vector<std::string> rows(std::max(g.height(), 0),
                                std::string(std::max(g.width(), 0), '.'));
  // Cells come from the server: one outside the room is not drawn.
  auto put = [&](const v1::Cell& c, char ch) {
    if (c.x() >= 1 && c.x() <= g.width() && c.y() >= 1 && c.y() <= g.height()) {
      rows[c.y() - 1][c.x() - 1] = ch;
    }
  };
  for (const v1::Cell& c : BlockedCells(g)) put(c, '#');
  for (size_t i = 0; i < path.size(); ++i) {
    put(path[i], static_cast<char>('0' + i % 10));
  }
  for (const v1::Cell& c : g.goals()) put(c, 'G');
  if (!path.empty()) {
    put(path[0], 'S');
  } else if (g.has_start()) {
    put(g.start(), 'S');
  }
  std::string out;
  for (const std::string& row : rows) absl::StrAppend(&out, row, "\n");
  return out;
}

std::string SvgTrajectories(const v1::GridWorld& g,
                            const std::vector<Path>& paths,
                            const std::vector<std::string>& titles) {
  const int n = static_cast<int>(paths.size());
  const int columns = std::max(1, std::min(n, 6));
  const int rows = std::max(1, (n + columns - 1) / columns);
  const double panel = 160, cell = panel / std::max(g.width(), g.height());
  const double pad = 24;
  std::string svg = absl::StrFormat(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" "
      "height=\"%.0f\" font-family=\"sans-serif\" font-size=\"11\">\n"
      "<rect width=\"100%%\" height=\"100%%\" fill=\"white\"/>\n",
      columns * (panel + pad) + pad, rows * (panel + pad) + pad);
  for (int i = 0; i < n; ++i) {
    const double x0 = pad + (i % columns) * (panel + pad);
    const double y0 = pad + (i / columns) * (panel + pad);
    DrawRoom(g, x0, y0, cell, &svg);
    DrawPath(paths[i], x0, y0, cell, "#1f5fbf", &svg);
    absl::StrAppendFormat(
        &svg, "<text x=\"%.1f\" y=\"%.1f\">%s</text>\n", x0, y0 - 6,
        i < static_cast<int>(titles.size()) ? titles[i] : absl::StrCat(i + 1));
  }
  return svg + "</svg>\n";
}

std::string SvgHeatMap(
    const v1::GridWorld& g, const std::vector<double>& values,
    const google::protobuf::RepeatedPtrField<v1::Cell>& state_cells,
    const std::vector<Path>& paths, const std::vector<std::string>& labels,
    const std::string& title) {
  const double size = 480, cell = size / std::max(g.width(), g.height());
  const double pad = 30;
  // value_at[y - 1][x - 1]: the value drawn in cell (x, y), NaN for none.
  std::vector<std::vector<double>> value_at(
      std::max(g.height(), 0),
      std::vector<double>(std::max(g.width(), 0), NAN));
  const int states = std::min<int>(values.size(), state_cells.size());
  for (int s = 0; s < states; ++s) {
    const v1::Cell& c = state_cells[s];
    if (c.x() < 1 || c.x() > g.width() || c.y() < 1 || c.y() > g.height()) {
      continue;
    }
    double& v = value_at[c.y() - 1][c.x() - 1];
    if (std::isnan(v) || values[s] > v) v = values[s];
  }
  double lo = INFINITY, hi = -INFINITY;
  for (const std::vector<double>& row : value_at) {
    for (double v : row) {
      if (std::isfinite(v)) {
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
    }
  }
  std::string svg = absl::StrFormat(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" "
      "height=\"%.0f\" font-family=\"sans-serif\" font-size=\"12\">\n"
      "<rect width=\"100%%\" height=\"100%%\" fill=\"white\"/>\n"
      "<text x=\"%.0f\" y=\"18\">%s</text>\n",
      size + 2 * pad, size + 2 * pad, pad, title);
  // 64 colour levels; a run of equal colour in a row is one rectangle, which
  // keeps a 60 x 60 map small.
  auto fill_of = [&](int x, int y) -> std::string {
    const double v = value_at[y - 1][x - 1];
    if (!std::isfinite(v)) return "#bbbbbb";
    const double raw = hi > lo ? (v - lo) / (hi - lo) : 1.0;
    const double f = std::round(raw * 63) / 63;
    return absl::StrFormat(
        "rgb(%d,%d,%d)", static_cast<int>(40 + 200 * f),
        static_cast<int>(60 + 60 * (1 - std::abs(2 * f - 1))),
        static_cast<int>(40 + 200 * (1 - f)));
  };
  for (int y = 1; y <= g.height(); ++y) {
    for (int x = 1; x <= g.width();) {
      const std::string fill = fill_of(x, y);
      int run = 1;
      while (x + run <= g.width() && fill_of(x + run, y) == fill) ++run;
      absl::StrAppendFormat(&svg,
                            "<rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" "
                            "height=\"%.2f\" fill=\"%s\"/>\n",
                            pad + cell * (x - 1), pad + cell * (y - 1),
                            cell * run, cell, fill);
      x += run;
    }
  }
  DrawRoom(g, pad, pad, cell, &svg);
  const char* colours[] = {"#00e060", "#fff200", "#ffffff", "#ff40ff"};
  for (size_t i = 0; i < paths.size(); ++i) {
    DrawPath(paths[i], pad, pad, cell, colours[i % 4], &svg);
    if (!paths[i].empty() && i < labels.size()) {
      absl::StrAppendFormat(&svg,
                            "<text x=\"%.1f\" y=\"%.1f\" fill=\"black\" "
                            "font-weight=\"bold\">%s</text>\n",
                            pad + cell * paths[i][0].x(),
                            pad + cell * (paths[i][0].y() - 1), labels[i]);
    }
  }
  absl::StrAppendFormat(&svg,
                        "<text x=\"%.0f\" y=\"%.0f\">V_0 from %.3g (blue) to "
                        "%.3g (red); grey: no plan</text>\n",
                        pad, size + pad + 20, lo, hi);
  return svg + "</svg>\n";
}

std::string StopName(v1::StopReason reason) {
  if (!v1::StopReason_IsValid(reason)) return absl::StrCat(reason);
  const std::string& name = v1::StopReason_Name(reason);
  constexpr absl::string_view kPrefix = "STOP_REASON_";
  return absl::StartsWith(name, kPrefix) ? name.substr(kPrefix.size()) : name;
}

std::string BudgetStopNote(const v1::Summary& summary) {
  const v1::Progress& p = summary.progress();
  std::string budget;
  switch (summary.stop_reason()) {
    case v1::STOP_REASON_NODE_LIMIT:
      budget = absl::StrFormat(
          "its node budget (%d nodes expanded; --max_nodes, "
          "budget.max_nodes)",
          p.nodes_expanded());
      break;
    case v1::STOP_REASON_MEMORY_LIMIT:
      budget = absl::StrFormat(
          "its memory budget (%.1f MiB in use; --max_memory_bytes, "
          "budget.max_memory_bytes)",
          static_cast<double>(p.memory_bytes()) / (1 << 20));
      break;
    default:
      return "";
  }
  const std::string found =
      p.solutions() == 0
          ? std::string("before finding a sequence")
          : absl::StrFormat(
                "after %d solutions, which are valid results; more may exist",
                p.solutions());
  return absl::StrFormat(
      "note: the search stopped at %s %s: raise the budget (up to the "
      "server's cap) to search further",
      budget, found);
}

}  // namespace kplan::client
