"""Deterministic SVG figures: trajectories and value maps drawn from the
cells the server returned, and two small charts.

Cells are (x, y), 1-based, as in the messages; a value map is a dict from
cell to V_0 (from ScapResult.values and state_cells), so nothing here
depends on how the server numbers states.
"""

import math


def _esc(s):
    return s.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def _head(w, h, size):
    return ('<svg xmlns="http://www.w3.org/2000/svg" width="%.0f" '
            'height="%.0f" font-family="sans-serif" font-size="%d">\n'
            '<rect width="100%%" height="100%%" fill="white"/>\n' % (w, h,
                                                                     size))


def _room(grid, x0, y0, cell):
    out = ['<rect x="%.1f" y="%.1f" width="%.1f" height="%.1f" fill="none" '
           'stroke="#444" stroke-width="1"/>' % (
               x0, y0, cell * grid.width, cell * grid.height)]
    for (x, y) in grid.obstacles:
        out.append('<rect x="%.1f" y="%.1f" width="%.1f" height="%.1f" '
                   'fill="#222"/>' % (x0 + cell * (x - 1), y0 + cell * (y - 1),
                                      cell, cell))
    for (x, y) in grid.goals:
        out.append('<rect x="%.1f" y="%.1f" width="%.1f" height="%.1f" '
                   'fill="#e8b400"/>' % (x0 + cell * (x - 1),
                                         y0 + cell * (y - 1), cell, cell))
    return out


def _path(cells, x0, y0, cell, colour):
    if not cells:
        return []
    pts = " ".join("%.1f,%.1f" % (x0 + cell * (x - 0.5), y0 + cell * (y - 0.5))
                   for x, y in cells)
    return ['<polyline points="%s" fill="none" stroke="%s" '
            'stroke-width="%.1f" stroke-linejoin="round"/>' % (
                pts, colour, max(1.0, cell / 3)),
            '<circle cx="%.1f" cy="%.1f" r="%.1f" fill="%s"/>' % (
                x0 + cell * (cells[0][0] - 0.5),
                y0 + cell * (cells[0][1] - 0.5), max(2.0, cell / 2), colour)]


def trajectories(grid, paths, titles):
    """One panel per path (cells), six panels a row."""
    n = len(paths)
    columns = max(1, min(n, 6))
    rows = max(1, (n + columns - 1) // columns)
    panel, pad = 160.0, 24.0
    cell = panel / max(grid.width, grid.height, 1)
    parts = [_head(columns * (panel + pad) + pad, rows * (panel + pad) + pad,
                   11)]
    for i, cells in enumerate(paths):
        x0 = pad + (i % columns) * (panel + pad)
        y0 = pad + (i // columns) * (panel + pad)
        parts += _room(grid, x0, y0, cell)
        parts += _path(cells, x0, y0, cell, "#1f5fbf")
        parts.append('<text x="%.1f" y="%.1f">%s</text>' % (
            x0, y0 - 6, _esc(titles[i] if i < len(titles) else str(i + 1))))
    return parts[0] + "\n".join(parts[1:]) + "\n</svg>\n"


def heat_map(grid, values, paths, labels, title):
    """V_0 by cell (blue low, red high, grey where not finite or absent),
    with the plans' paths on top."""
    size, pad = 480.0, 30.0
    cell = size / max(grid.width, grid.height, 1)
    finite = [v for v in values.values() if math.isfinite(v)]
    lo = min(finite) if finite else math.inf
    hi = max(finite) if finite else -math.inf

    def fill(x, y):
        v = values.get((x, y))
        if v is None or not math.isfinite(v):
            return "#bbbbbb"
        raw = (v - lo) / (hi - lo) if hi > lo else 1.0
        f = round(raw * 63) / 63
        return "rgb(%d,%d,%d)" % (int(40 + 200 * f),
                                  int(60 + 60 * (1 - abs(2 * f - 1))),
                                  int(40 + 200 * (1 - f)))

    parts = [_head(size + 2 * pad, size + 2 * pad, 12) +
             '<text x="%.0f" y="18">%s</text>\n' % (pad, _esc(title))]
    for y in range(1, grid.height + 1):
        x = 1
        while x <= grid.width:
            f = fill(x, y)
            run = 1
            while x + run <= grid.width and fill(x + run, y) == f:
                run += 1
            parts.append('<rect x="%.2f" y="%.2f" width="%.2f" height="%.2f" '
                         'fill="%s"/>' % (pad + cell * (x - 1),
                                          pad + cell * (y - 1), cell * run,
                                          cell, f))
            x += run
    parts += _room(grid, pad, pad, cell)
    colours = ["#00e060", "#fff200", "#ffffff", "#ff40ff"]
    for i, cells in enumerate(paths):
        parts += _path(cells, pad, pad, cell, colours[i % 4])
        if cells and i < len(labels):
            parts.append('<text x="%.1f" y="%.1f" fill="black" '
                         'font-weight="bold">%s</text>' % (
                             pad + cell * cells[0][0],
                             pad + cell * (cells[0][1] - 1), _esc(labels[i])))
    parts.append('<text x="%.0f" y="%.0f">V_0 from %s (blue) to %s (red); '
                 'grey: no plan</text>' % (pad, size + pad + 20, _g3(lo),
                                           _g3(hi)))
    return parts[0] + "\n".join(parts[1:]) + "\n</svg>\n"


def _g3(v):
    if math.isinf(v):
        return "inf" if v > 0 else "-inf"
    return "%.3g" % v


# ------------------------------------------------------------------ charts --

class Plot:
    """A minimal deterministic SVG chart (one or more panels)."""

    def __init__(self, width, height):
        self.w, self.h = width, height
        self.parts = []

    def add(self, s):
        self.parts.append(s)

    def text(self, x, y, s, anchor="start", size=12, extra=""):
        self.add('<text x="%.1f" y="%.1f" font-size="%d" text-anchor="%s"%s>'
                 '%s</text>' % (x, y, size, anchor, extra, _esc(s)))

    def svg(self):
        head = ('<svg xmlns="http://www.w3.org/2000/svg" width="%d" '
                'height="%d" font-family="sans-serif">\n'
                '<rect width="100%%" height="100%%" fill="white"/>\n'
                % (self.w, self.h))
        return head + "\n".join(self.parts) + "\n</svg>\n"


class Axes:
    def __init__(self, plot, x0, y0, w, h, xr, yr, xlog=False, ylog=False):
        self.p, self.x0, self.y0, self.w, self.h = plot, x0, y0, w, h
        self.xr, self.yr, self.xlog, self.ylog = xr, yr, xlog, ylog
        plot.add('<rect x="%.1f" y="%.1f" width="%.1f" height="%.1f" '
                 'fill="none" stroke="#444"/>' % (x0, y0, w, h))

    @staticmethod
    def _t(v, r, log):
        if log:
            v, r = math.log10(v), (math.log10(r[0]), math.log10(r[1]))
        return (v - r[0]) / (r[1] - r[0])

    def X(self, v):
        return self.x0 + self.w * self._t(v, self.xr, self.xlog)

    def Y(self, v):
        return self.y0 + self.h * (1 - self._t(v, self.yr, self.ylog))

    def xticks(self, ticks, label):
        for v, s in ticks:
            x = self.X(v)
            self.p.add('<line x1="%.1f" y1="%.1f" x2="%.1f" y2="%.1f" '
                       'stroke="#444"/>' % (x, self.y0 + self.h, x,
                                            self.y0 + self.h + 4))
            self.p.text(x, self.y0 + self.h + 17, s, "middle", 11)
        self.p.text(self.x0 + self.w / 2, self.y0 + self.h + 34, label,
                    "middle")

    def yticks(self, ticks, label):
        for v, s in ticks:
            y = self.Y(v)
            self.p.add('<line x1="%.1f" y1="%.1f" x2="%.1f" y2="%.1f" '
                       'stroke="#ddd"/>' % (self.x0, y, self.x0 + self.w, y))
            self.p.text(self.x0 - 6, y + 4, s, "end", 11)
        self.p.add('<text x="%.1f" y="%.1f" font-size="12" '
                   'text-anchor="middle" transform="rotate(-90 %.1f %.1f)">'
                   '%s</text>' % (self.x0 - 42, self.y0 + self.h / 2,
                                  self.x0 - 42, self.y0 + self.h / 2,
                                  _esc(label)))

    def polyline(self, pts, colour, width=2, dash=None):
        d = ' stroke-dasharray="%s"' % dash if dash else ""
        self.p.add('<polyline points="%s" fill="none" stroke="%s" '
                   'stroke-width="%.1f"%s/>' % (
                       " ".join("%.1f,%.1f" % (self.X(x), self.Y(y))
                                for x, y in pts), colour, width, d))

    def dot(self, x, y, colour, r=3.5):
        self.p.add('<circle cx="%.1f" cy="%.1f" r="%.1f" fill="%s"/>' % (
            self.X(x), self.Y(y), r, colour))


def nice_ticks(lo, hi, n=5):
    span = hi - lo
    step = 10 ** math.floor(math.log10(span / n))
    for m in (1, 2, 5, 10):
        if span / (step * m) <= n:
            step *= m
            break
    v = math.ceil(lo / step) * step
    out = []
    while v <= hi + 1e-9:
        out.append((v, ("%.0f" if step >= 1 else "%.1f" if step >= 0.1
                        else "%.2f") % v))
        v += step
    return out
