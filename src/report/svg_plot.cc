#include "report/svg_plot.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <tuple>

#include <fmt/format.h>

namespace carbench::report {

namespace {

constexpr const char* kFont = "DejaVu Sans, Helvetica, Arial, sans-serif";
constexpr double kCharWidth = 0.58;  // average glyph width per px of font size (for layout only)

double textWidth(std::string_view text, double font_px) {
  // UTF-8 continuation bytes do not start a glyph.
  std::size_t glyphs = 0;
  for (unsigned char c : text) glyphs += (c & 0xC0) != 0x80 ? 1 : 0;
  return static_cast<double>(glyphs) * font_px * kCharWidth;
}

// Pixel coordinates with one decimal: enough for a screen, small files.
std::string px(double v) { return formatFixed(v, 1); }

std::string truncateText(const std::string& text, double max_px, double font_px) {
  if (textWidth(text, font_px) <= max_px) return text;
  std::string out;
  for (unsigned char c : text) {
    if (textWidth(out, font_px) + 2 * font_px * kCharWidth > max_px && (c & 0xC0) != 0x80) break;
    out += static_cast<char>(c);
  }
  return out + "…";
}

// Greedy word wrap into at most `max_lines` lines; the last one is cut with an ellipsis.
std::vector<std::string> wrapText(const std::string& text, double max_px, double font_px, std::size_t max_lines) {
  std::vector<std::string> lines;
  std::string line;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find(' ', pos);
    if (end == std::string::npos) end = text.size();
    const std::string word = text.substr(pos, end - pos);
    const std::string candidate = line.empty() ? word : line + " " + word;
    if (!line.empty() && textWidth(candidate, font_px) > max_px) {
      if (lines.size() + 1 == max_lines) {
        lines.push_back(truncateText(line + " " + text.substr(pos), max_px, font_px));
        return lines;
      }
      lines.push_back(line);
      line = word;
    } else {
      line = candidate;
    }
    pos = end + 1;
  }
  if (!line.empty()) lines.push_back(truncateText(line, max_px, font_px));
  return lines;
}

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  bool empty() const { return !(lo <= hi); }
  double span() const { return hi - lo; }
};

// Resolves an axis range from the data: fixed ends stay, free ends get `pad` of the span.
Range resolveRange(Range data, const Axis& axis, double pad) {
  if (!axis.categories.empty()) return {-0.5, static_cast<double>(axis.categories.size()) - 0.5};
  if (axis.include_zero) data.add(0.0);
  if (axis.has_min) data.lo = axis.has_max ? std::min(axis.min, axis.max) : axis.min;
  if (axis.has_max) data.hi = axis.has_min ? std::max(axis.min, axis.max) : axis.max;
  if (data.empty()) data = {0.0, 1.0};
  if (data.span() <= 0.0) {
    const double half = data.lo != 0.0 ? std::abs(data.lo) * 0.1 : 1.0;
    if (!axis.has_min) data.lo -= half;
    if (!axis.has_max) data.hi += half;
    if (data.span() <= 0.0) data.hi = data.lo + 2 * half;
    return data;
  }
  const double p = pad * data.span();
  if (!axis.has_min) data.lo -= p;
  if (!axis.has_max) data.hi += p;
  return data;
}

struct Frame {
  double left = 0, top = 0, width = 0, height = 0;  // plot area in px
  Range x, y;
  double sx = 1, sy = 1;  // px per data unit
  double mapX(double v) const { return left + (v - x.lo) * sx; }
  double mapY(double v) const { return top + height - (v - y.lo) * sy; }
};

struct LegendItem {
  std::string kind;  // line | marker | patch | band
  std::string label, color, dash, symbol;
  double width = 1.6;
};

std::string markerSvg(const std::string& symbol, double x, double y, double r, const std::string& color) {
  if (symbol == "square") {
    return fmt::format(R"(<rect x="{}" y="{}" width="{}" height="{}" fill="{}" stroke="#ffffff" stroke-width="1"/>)",
                       px(x - r), px(y - r), px(2 * r), px(2 * r), color);
  }
  if (symbol == "triangle") {
    return fmt::format(R"(<polygon points="{},{} {},{} {},{}" fill="{}" stroke="#ffffff" stroke-width="1"/>)", px(x),
                       px(y - 1.2 * r), px(x - 1.1 * r), px(y + 0.8 * r), px(x + 1.1 * r), px(y + 0.8 * r), color);
  }
  return fmt::format(R"(<circle cx="{}" cy="{}" r="{}" fill="{}" stroke="#ffffff" stroke-width="1"/>)", px(x), px(y),
                     px(r), color);
}

// Title, subtitle and legend rows above the plot; returns the SVG and the height used.
std::pair<std::string, double> header(const std::string& title, const std::string& subtitle,
                                      const std::vector<LegendItem>& legend, double width, double left) {
  std::string out;
  double y = 22;
  if (!title.empty()) {
    out += fmt::format(R"(<text class="title" x="{}" y="{}" font-size="15" font-weight="bold" fill="#222">{}</text>)",
                       px(left), px(y), escapeXml(truncateText(title, width - left - 10, 15)));
    y += 18;
  }
  if (!subtitle.empty()) {
    const auto lines = wrapText(subtitle, width - left - 10, 12, 4);
    for (const auto& line : lines) {
      out += fmt::format(R"(<text class="subtitle" x="{}" y="{}" font-size="12" fill="#555">{}</text>)", px(left), px(y),
                         escapeXml(line));
      y += 15;
    }
    y += 1;
  }
  if (!legend.empty()) {
    out += R"(<g class="legend" font-size="12" fill="#333">)";
    double x = left;
    y += 4;
    for (const auto& item : legend) {
      const double w = 30 + textWidth(item.label, 12) + 18;
      if (x + w > width - 8 && x > left) {
        x = left;
        y += 18;
      }
      const double cy = y;
      if (item.kind == "line") {
        out += fmt::format(R"(<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="{}" stroke-width="{}"{}/>)", px(x),
                           px(cy - 4), px(x + 24), px(cy - 4), item.color, formatFixed(std::max(item.width, 2.0), 1),
                           item.dash.empty() ? "" : fmt::format(R"( stroke-dasharray="{}")", item.dash));
      } else if (item.kind == "marker") {
        out += markerSvg(item.symbol, x + 12, cy - 4, 5, item.color);
      } else {
        out += fmt::format(R"(<rect x="{}" y="{}" width="24" height="10" fill="{}" stroke="{}"/>)", px(x), px(cy - 9),
                           item.color, item.kind == "band" ? item.color : item.dash);
      }
      out += fmt::format(R"(<text x="{}" y="{}">{}</text>)", px(x + 30), px(cy), escapeXml(item.label));
      x += w;
    }
    out += "</g>";
    y += 8;
  }
  return {out, y + 6};
}

constexpr double kSlantDeg = 40;  // category labels that do not fit across their slots

// The extra height category labels need when they are slanted (they do not fit their slots); 0
// when they fit across.
double slantedLabelsHeight(const std::vector<std::string>& labels, double slot) {
  double widest = 0;
  for (const auto& c : labels) widest = std::max(widest, textWidth(c, 11));
  if (widest <= slot - 4) return 0.0;
  const double a = kSlantDeg * 3.14159265358979 / 180.0;
  return widest * std::sin(a) + 11 * std::cos(a) - 8;
}

std::string axisTicksX(const Frame& f, const Ticks& ticks, const Axis& axis, double slant_h) {
  std::string out = fmt::format(R"(<g class="axis x" font-size="11" fill="#333" text-anchor="middle">)");
  const double base = f.top + f.height;
  if (!axis.categories.empty()) {
    for (std::size_t i = 0; i < axis.categories.size(); ++i) {
      const double x = f.mapX(static_cast<double>(i));
      out += fmt::format(R"(<line x1="{0}" y1="{1}" x2="{0}" y2="{2}" stroke="#333"/>)", px(x), px(base), px(base + 5));
      if (slant_h > 0) {
        out += fmt::format(R"~(<text class="tick" x="{0}" y="{1}" text-anchor="end" transform="rotate(-{2} {0} {1})">{3}</text>)~",
                           px(x), px(base + 14), formatFixed(kSlantDeg, 0), escapeXml(axis.categories[i]));
      } else {
        out += fmt::format(R"(<text class="tick" x="{}" y="{}">{}</text>)", px(x), px(base + 18), escapeXml(axis.categories[i]));
      }
    }
  } else {
    for (double v : ticks.values) {
      const double x = f.mapX(v);
      out += fmt::format(R"(<line x1="{0}" y1="{1}" x2="{0}" y2="{2}" stroke="#333"/>)", px(x), px(base), px(base + 5));
      out += fmt::format(R"(<text class="tick" x="{}" y="{}">{}</text>)", px(x), px(base + 18),
                         formatFixed(v, ticks.decimals));
    }
  }
  out += fmt::format(R"(<text class="label" x="{}" y="{}" font-size="12">{}</text>)", px(f.left + f.width / 2),
                     px(base + 38 + slant_h), escapeXml(axis.label));
  return out + "</g>";
}

std::string axisTicksY(const Frame& f, const Ticks& ticks, const Axis& axis, double label_x) {
  std::string out = R"(<g class="axis y" font-size="11" fill="#333" text-anchor="end">)";
  if (!axis.categories.empty()) {
    for (std::size_t i = 0; i < axis.categories.size(); ++i) {
      const double y = f.mapY(static_cast<double>(i));
      out += fmt::format(R"(<line x1="{0}" y1="{1}" x2="{2}" y2="{1}" stroke="#333"/>)", px(f.left - 5), px(y), px(f.left));
      out += fmt::format(R"(<text class="tick" x="{}" y="{}">{}</text>)", px(f.left - 8), px(y + 4),
                         escapeXml(axis.categories[i]));
    }
  } else {
    for (double v : ticks.values) {
      const double y = f.mapY(v);
      out += fmt::format(R"(<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="#333"/>)", px(f.left - 5), px(y), px(f.left),
                         px(y));
      out += fmt::format(R"(<text class="tick" x="{}" y="{}">{}</text>)", px(f.left - 8), px(y + 4),
                         formatFixed(v, ticks.decimals));
    }
  }
  const double cy = f.top + f.height / 2;
  out += fmt::format(R"~(<text class="label" x="{0}" y="{1}" font-size="12" text-anchor="middle" transform="rotate(-90 {0} {1})">{2}</text>)~",
                     px(label_x), px(cy), escapeXml(truncateText(axis.label, f.height + 40, 12)));
  return out + "</g>";
}

double maxTickLabelWidth(const Ticks& ticks, const Axis& axis) {
  double w = 0;
  if (!axis.categories.empty()) {
    for (const auto& c : axis.categories) w = std::max(w, textWidth(c, 11));
  } else {
    for (double v : ticks.values) w = std::max(w, textWidth(formatFixed(v, ticks.decimals), 11));
  }
  return w;
}

// Legend entries, in drawing order.
std::vector<LegendItem> legendItems(const PlotSpec& spec) {
  std::vector<LegendItem> legend;
  for (const auto& b : spec.bands) {
    if (!b.label.empty()) legend.push_back({"band", b.label, b.color, "", "", 1});
  }
  if (!spec.shapes.empty() && !spec.shapes_label.empty()) {
    legend.push_back({"patch", spec.shapes_label, spec.shapes.front().fill, spec.shapes.front().stroke, "", 1});
  }
  for (const auto& h : spec.hlines) {
    if (!h.label.empty()) legend.push_back({"line", h.label, h.color, h.dash, "", 1.2});
  }
  for (const auto& s : spec.series) {
    if (!s.label.empty()) legend.push_back({"line", s.label, s.color, s.dash, "", s.width});
  }
  for (const auto& m : spec.markers) {
    if (!m.label.empty()) legend.push_back({"marker", m.label, m.color, "", m.symbol, 1});
  }
  return legend;
}

// The x and y ranges of everything drawn: series, shapes, markers and (y only) reference lines.
std::pair<Range, Range> dataRanges(const PlotSpec& spec) {
  Range xr, yr;
  for (const auto& s : spec.series) {
    const std::size_t n = std::min(s.x.size(), s.y.size());
    for (std::size_t i = 0; i < n; ++i) {
      if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) {
        xr.add(s.x[i]);
        yr.add(s.y[i]);
      }
    }
  }
  for (const auto& sh : spec.shapes) {
    if (sh.radius > 0) {
      xr.add(sh.centre.x - sh.radius);
      xr.add(sh.centre.x + sh.radius);
      yr.add(sh.centre.y - sh.radius);
      yr.add(sh.centre.y + sh.radius);
    }
    for (const auto& p : sh.polygon) {
      xr.add(p.x);
      yr.add(p.y);
    }
  }
  for (const auto& m : spec.markers) {
    xr.add(m.at.x);
    yr.add(m.at.y);
  }
  for (const auto& h : spec.hlines) yr.add(h.y);
  return {xr, yr};
}

// Where a plot's parts go: the figure's size, the plot area with its ranges, the ticks.
struct PlotLayout {
  double width = 0, height = 0;
  double slant_h = 0;  // the extra height of slanted category labels under the x axis
  Frame f;
  Ticks xt, yt;
};

constexpr double kPlotMarginRight = 24;
constexpr double kPlotMarginBottom = 50;

// Equal axes: fit the x range to the width, then grow whichever range is needed so that one
// data unit is the same number of pixels on both axes; ticks share one step.
void fitEqualAspect(const PlotSpec& spec, PlotLayout& l) {
  Frame& f = l.f;
  const Ticks guess = niceTicks(f.y.lo, f.y.hi, 8);
  f.left = std::max(56.0, maxTickLabelWidth(guess, spec.y) + 34);
  f.width = l.width - f.left - kPlotMarginRight;
  double s = f.width / f.x.span();
  double plot_h = f.y.span() * s;
  if (plot_h > spec.max_plot_height) {
    s = spec.max_plot_height / f.y.span();
    plot_h = spec.max_plot_height;
    const double grow = (f.width / s - f.x.span()) / 2;
    f.x.lo -= grow;
    f.x.hi += grow;
  } else if (plot_h < spec.min_plot_height) {
    plot_h = spec.min_plot_height;
    const double grow = (plot_h / s - f.y.span()) / 2;
    f.y.lo -= grow;
    f.y.hi += grow;
  }
  f.height = plot_h;
  f.sx = f.sy = s;
  const double step = niceStep(std::max(f.x.span(), f.y.span()), static_cast<int>(std::max(f.width, f.height) / 85));
  l.xt = ticksWithStep(f.x.lo, f.x.hi, step);
  l.yt = ticksWithStep(f.y.lo, f.y.hi, step);
  l.height = f.top + f.height + kPlotMarginBottom;
}

// About `target` intervals over the range; an integer axis never gets a step below 1.
Ticks axisTicks(const Range& r, const Axis& axis, int target) {
  const double step = niceStep(r.span(), target);
  return ticksWithStep(r.lo, r.hi, axis.integer ? std::max(1.0, step) : step);
}

// Free axes: the plot area fills the figure's height, each axis scaled on its own.
void fitFreeAxes(const PlotSpec& spec, PlotLayout& l) {
  Frame& f = l.f;
  f.height = std::max(60.0, l.height - f.top - kPlotMarginBottom);
  l.yt = axisTicks(f.y, spec.y, std::max(4, static_cast<int>(f.height / 40)));
  f.left = std::max(56.0, maxTickLabelWidth(l.yt, spec.y) + 34);
  f.width = l.width - f.left - kPlotMarginRight;
  l.xt = axisTicks(f.x, spec.x, std::max(2, static_cast<int>(f.width / 90)));
  f.sx = f.width / f.x.span();
  f.sy = f.height / f.y.span();
}

PlotLayout layoutPlot(const PlotSpec& spec, double head_h) {
  const auto [xr, yr] = dataRanges(spec);
  PlotLayout l;
  l.width = std::max(spec.width, 240);
  l.height = std::max(spec.height, 160);
  l.f.x = resolveRange(xr, spec.x, spec.equal_aspect ? 0.03 : 0.0);
  l.f.y = resolveRange(yr, spec.y, spec.equal_aspect ? 0.03 : 0.06);
  l.f.top = head_h;
  if (spec.equal_aspect) {
    fitEqualAspect(spec, l);
  } else {
    fitFreeAxes(spec, l);
  }
  if (!spec.x.categories.empty()) {
    l.slant_h = slantedLabelsHeight(spec.x.categories, l.f.width / static_cast<double>(spec.x.categories.size()));
    l.height += l.slant_h;
  }
  return l;
}

// The <svg> element's opening with the data attributes, a white background and the clip path.
std::string plotOpening(const PlotSpec& spec, const PlotLayout& l, const std::string& clip) {
  const Frame& f = l.f;
  std::string out = fmt::format(
      R"(<svg xmlns="http://www.w3.org/2000/svg" class="plot"{} width="{}" height="{}" viewBox="0 0 {} {}" font-family="{}" )"
      R"(data-x-min="{}" data-x-max="{}" data-y-min="{}" data-y-max="{}" data-px-per-x="{}" data-px-per-y="{}" role="img">)",
      spec.id.empty() ? "" : fmt::format(R"( id="{}")", escapeXml(spec.id)), px(l.width), px(l.height), px(l.width),
      px(l.height), kFont, formatSignificant(f.x.lo, 8), formatSignificant(f.x.hi, 8), formatSignificant(f.y.lo, 8),
      formatSignificant(f.y.hi, 8), formatSignificant(f.sx, 8), formatSignificant(f.sy, 8));
  out += fmt::format("<title>{}</title>", escapeXml(spec.title));
  out += fmt::format(R"(<rect x="0" y="0" width="{}" height="{}" fill="#ffffff"/>)", px(l.width), px(l.height));
  out += fmt::format(R"(<defs><clipPath id="{}"><rect x="{}" y="{}" width="{}" height="{}"/></clipPath></defs>)",
                     escapeXml(clip), px(f.left), px(f.top), px(f.width), px(f.height));
  return out;
}

std::string bandsSvg(const PlotSpec& spec, const Frame& f, const std::string& clipped) {
  std::string out = fmt::format(R"(<g class="bands" {}>)", clipped);
  for (const auto& b : spec.bands) {
    const double x0 = std::clamp(f.mapX(std::min(b.x0, b.x1)), f.left, f.left + f.width);
    const double x1 = std::clamp(f.mapX(std::max(b.x0, b.x1)), f.left, f.left + f.width);
    out += fmt::format(R"(<rect x="{}" y="{}" width="{}" height="{}" fill="{}"><title>{}</title></rect>)", px(x0),
                       px(f.top), px(x1 - x0), px(f.height), b.color, escapeXml(b.label));
  }
  return out + "</g>";
}

// Grid lines at the ticks of numeric axes.
std::string gridSvg(const PlotSpec& spec, const PlotLayout& l) {
  const Frame& f = l.f;
  std::string out = R"(<g class="grid" stroke="#e3e3e3" stroke-width="1">)";
  if (spec.x.categories.empty()) {
    for (double v : l.xt.values) {
      out += fmt::format(R"(<line x1="{0}" y1="{1}" x2="{0}" y2="{2}"/>)", px(f.mapX(v)), px(f.top), px(f.top + f.height));
    }
  }
  if (spec.y.categories.empty()) {
    for (double v : l.yt.values) {
      out += fmt::format(R"(<line x1="{1}" y1="{0}" x2="{2}" y2="{0}"/>)", px(f.mapY(v)), px(f.left), px(f.left + f.width));
    }
  }
  return out + "</g>";
}

std::string shapesSvg(const PlotSpec& spec, const Frame& f, const std::string& clipped) {
  if (spec.shapes.empty()) return "";
  std::string out = fmt::format(R"(<g class="shapes" {} stroke-width="1">)", clipped);
  for (const auto& sh : spec.shapes) {
    const std::string tip = sh.tooltip.empty() ? "" : fmt::format("<title>{}</title>", escapeXml(sh.tooltip));
    if (sh.radius > 0) {
      out += fmt::format(R"(<circle class="shape" cx="{}" cy="{}" r="{}" fill="{}" stroke="{}">{}</circle>)",
                         px(f.mapX(sh.centre.x)), px(f.mapY(sh.centre.y)), px(std::max(0.5, sh.radius * f.sx)),
                         sh.fill, sh.stroke, tip);
    } else if (sh.polygon.size() >= 3) {
      std::string pts;
      for (const auto& p : sh.polygon) pts += fmt::format("{},{} ", px(f.mapX(p.x)), px(f.mapY(p.y)));
      pts.pop_back();
      out += fmt::format(R"(<polygon class="shape" points="{}" fill="{}" stroke="{}">{}</polygon>)", pts, sh.fill,
                         sh.stroke, tip);
    }
  }
  return out + "</g>";
}

std::string hlinesSvg(const PlotSpec& spec, const Frame& f, const std::string& clipped) {
  std::string out;
  for (const auto& h : spec.hlines) {
    const double y = f.mapY(h.y);
    out += fmt::format(R"(<line class="hline" x1="{}" y1="{}" x2="{}" y2="{}" stroke="{}" stroke-width="1.2"{} {}/>)",
                       px(f.left), px(y), px(f.left + f.width), px(y), h.color,
                       h.dash.empty() ? "" : fmt::format(R"( stroke-dasharray="{}")", h.dash), clipped);
  }
  return out;
}

// One series: a polyline per run of finite points, then its dots (if it has markers).
std::string seriesSvg(const Series& s, std::size_t index, const Frame& f) {
  std::string out, pts, dots;
  std::size_t count = 0;
  auto flush = [&] {
    if (count > 0) {
      out += fmt::format(
          R"(<polyline class="series" data-series="{}" data-label="{}" data-points="{}" stroke="{}" stroke-width="{}"{}{} points="{}"/>)",
          index, escapeXml(s.label), count, s.color, formatFixed(s.width, 1),
          s.dash.empty() ? "" : fmt::format(R"( stroke-dasharray="{}")", s.dash),
          s.opacity < 1.0 ? fmt::format(R"( stroke-opacity="{}")", formatFixed(s.opacity, 2)) : "", pts);
    }
    pts.clear();
    count = 0;
  };
  const std::size_t n = std::min(s.x.size(), s.y.size());
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) {
      flush();
      continue;
    }
    if (count > 0) pts += ' ';
    pts += fmt::format("{},{}", px(f.mapX(s.x[i])), px(f.mapY(s.y[i])));
    ++count;
    if (s.markers) {
      dots += fmt::format(R"(<circle cx="{}" cy="{}" r="3.2" fill="{}" stroke="#ffffff" stroke-width="0.8"/>)",
                          px(f.mapX(s.x[i])), px(f.mapY(s.y[i])), s.color);
    }
  }
  flush();
  return out + dots;
}

std::string dataSvg(const PlotSpec& spec, const Frame& f, const std::string& clipped) {
  std::string out = fmt::format(R"(<g class="data" {} fill="none" stroke-linejoin="round" stroke-linecap="round">)", clipped);
  for (std::size_t si = 0; si < spec.series.size(); ++si) out += seriesSvg(spec.series[si], si, f);
  return out + "</g>";
}

std::string markersSvg(const PlotSpec& spec, const Frame& f) {
  std::string out = R"(<g class="markers">)";
  for (const auto& m : spec.markers) out += markerSvg(m.symbol, f.mapX(m.at.x), f.mapY(m.at.y), 5.5, m.color);
  return out + "</g>";
}

// One colour scale of a heat map: the values it spans, which end is best, and the band around
// the best within which differences are noise and do not show.
struct ColourScale {
  Range vr;
  bool higher_is_better = false;
  double band = 0.0;

  double best() const { return higher_is_better ? vr.hi : vr.lo; }
  // Nothing differs by more than the band: one neutral colour, no best.
  bool flat() const { return vr.empty() || !(vr.span() > band); }
  bool tied(double v) const { return std::isfinite(v) && !flat() && std::abs(v - best()) <= band; }
  // 0 for the best (and everything within the band) .. 1 for the worst.
  double level(double v) const {
    if (flat()) return 0.5;
    return std::clamp((std::abs(v - best()) - band) / (vr.span() - band), 0.0, 1.0);
  }
  // The place on viridis: low values dark, high values bright.
  double colourT(double v) const {
    if (flat()) return 0.5;
    return higher_is_better ? 1.0 - level(v) : level(v);
  }
};

ColourScale makeScale(const HeatMapSpec& spec, const Range& vr) {
  ColourScale s{vr, spec.higher_is_better, 0.0};
  if (!vr.empty()) s.band = std::max(spec.resolution_abs, spec.resolution_rel * std::abs(s.best()));
  return s;
}

// Where a heat map's parts go: the value range, the colour bar's ticks, the margins, the cells.
struct HeatLayout {
  std::size_t rows = 0, cols = 0;
  Range vr;         // the values' range
  std::vector<ColourScale> scales;  // one, or one per row
  Ticks bar_ticks;  // on the colour bar
  double tick_w = 0;      // the widest colour bar tick label
  double ml = 0;          // left margin (the rows' labels)
  double cw = 0, ch = 0;  // one cell
  double total_w = 0, height = 0;
  double top = 0;  // the grid's top edge
  double grid_h = 0, bar_h = 0;
  bool slant = false;     // column labels at kSlantDeg (they do not fit across their cells)
  double xlab_h = 0;      // the height the column labels take
  std::string head_svg;

  // A cell's top-left corner.
  double cellX(std::size_t c) const { return ml + cw * static_cast<double>(c); }
  double cellY(std::size_t r) const { return top + grid_h - ch * static_cast<double>(r + 1); }
  const ColourScale& scaleOf(std::size_t r) const { return scales[scales.size() == 1 ? 0 : r]; }
  // Where a value sits on the colour bar, 0 (low) to 1 (high).
  double scaled(double v) const { return vr.span() > 0 ? (v - vr.lo) / vr.span() : 0.5; }
  std::string barLabel(double v) const {
    return vr.span() > 0 ? formatFixed(v, bar_ticks.decimals) : formatSignificant(v, 4);
  }
};

constexpr double kBarGap = 24;    // between the grid and the colour bar
constexpr double kBarWidth = 16;

double heatValue(const HeatMapSpec& spec, std::size_t r, std::size_t c) {
  return r < spec.values.size() && c < spec.values[r].size() ? spec.values[r][c] : std::numeric_limits<double>::quiet_NaN();
}

// The value range of the whole map and its colour scales (one per row with per_row_scale).
void setScales(const HeatMapSpec& spec, HeatLayout& l) {
  for (std::size_t r = 0; r < l.rows; ++r) {
    Range row;
    for (std::size_t c = 0; c < l.cols; ++c) {
      l.vr.add(heatValue(spec, r, c));
      row.add(heatValue(spec, r, c));
    }
    if (spec.per_row_scale) l.scales.push_back(makeScale(spec, row));
  }
  if (!spec.per_row_scale || l.scales.empty()) l.scales.assign(1, makeScale(spec, l.vr));
}

// Column labels across the cells when they fit, else slanted, whole, with the room they need
// below the grid (and left of it, for the first one).
void setColumnLabels(const HeatMapSpec& spec, HeatLayout& l) {
  double widest = 0;
  for (const auto& c : spec.x_categories) widest = std::max(widest, textWidth(c, 11));
  l.slant = widest > l.cw - 4;
  if (!l.slant) {
    l.xlab_h = 16;
    return;
  }
  const double a = kSlantDeg * 3.14159265358979 / 180.0;
  l.xlab_h = 10 + widest * std::sin(a) + 11 * std::cos(a);
  const double reach_left = widest * std::cos(a) - l.cw / 2 + 6;
  if (reach_left > l.ml) l.ml = reach_left;
}

HeatLayout layoutHeatMap(const HeatMapSpec& spec) {
  HeatLayout l;
  l.rows = spec.y_categories.size();
  l.cols = spec.x_categories.size();
  setScales(spec, l);
  double ylab_w = 0;
  for (const auto& c : spec.y_categories) ylab_w = std::max(ylab_w, textWidth(c, 11));
  // Colour bar ticks first: their labels decide the right margin.
  if (!l.vr.empty() && !spec.per_row_scale) {
    if (l.vr.span() > 0) {
      l.bar_ticks = niceTicks(l.vr.lo, l.vr.hi, 5);
    } else {
      l.bar_ticks.values = {l.vr.lo};
    }
  }
  for (double v : l.bar_ticks.values) l.tick_w = std::max(l.tick_w, textWidth(l.barLabel(v), 11));
  if (spec.per_row_scale) l.tick_w = textWidth("worst of its row", 11);
  l.ml = std::max(48.0, ylab_w + 18);
  const double mr = kBarGap + kBarWidth + 7 + l.tick_w + 34;  // colour bar, its ticks and its rotated label
  const double avail = std::max(120.0, spec.width - l.ml - mr);
  l.cw = std::clamp(avail / static_cast<double>(std::max<std::size_t>(1, l.cols)), 38.0, 120.0);
  l.ch = std::clamp(l.cw * 0.55, 26.0, 44.0);
  setColumnLabels(spec, l);
  l.total_w = std::max(l.ml + l.cw * static_cast<double>(l.cols) + mr, static_cast<double>(spec.width));
  double head_h = 0;
  std::tie(l.head_svg, head_h) = header(spec.title, spec.subtitle, {}, l.total_w, 12);
  l.top = head_h + 22;  // room for the rows' name above the grid
  l.grid_h = l.ch * static_cast<double>(l.rows);
  l.bar_h = std::max(l.grid_h, 140.0);
  l.height = l.top + std::max(l.grid_h + l.xlab_h + 36, l.bar_h + 24);
  return l;
}

double widestBand(const HeatLayout& l) {
  double b = 0;
  for (const auto& sc : l.scales) b = std::max(b, sc.band);
  return b;
}

// The <svg> element's opening with the data attributes, a white background and the hatch pattern.
std::string heatMapOpening(const HeatMapSpec& spec, const HeatLayout& l, const std::string& hatch) {
  std::string out = fmt::format(
      R"(<svg xmlns="http://www.w3.org/2000/svg" class="heatmap"{} width="{}" height="{}" viewBox="0 0 {} {}" font-family="{}" data-rows="{}" data-cols="{}" data-v-min="{}" data-v-max="{}" data-resolution="{}"{} role="img">)",
      spec.id.empty() ? "" : fmt::format(R"( id="{}")", escapeXml(spec.id)), px(l.total_w), px(l.height), px(l.total_w),
      px(l.height), kFont, l.rows, l.cols, l.vr.empty() ? "nan" : formatSignificant(l.vr.lo, 8),
      l.vr.empty() ? "nan" : formatSignificant(l.vr.hi, 8), formatSignificant(widestBand(l), 6),
      spec.per_row_scale ? R"( data-per-row="1")" : "");
  out += fmt::format("<title>{}</title>", escapeXml(spec.title));
  out += fmt::format(R"(<rect x="0" y="0" width="{}" height="{}" fill="#ffffff"/>)", px(l.total_w), px(l.height));
  out += fmt::format(
      R"~(<defs><pattern id="{}" width="6" height="6" patternUnits="userSpaceOnUse" patternTransform="rotate(45)"><rect width="6" height="6" fill="#eeeeee"/><line x1="0" y1="0" x2="0" y2="6" stroke="#cccccc" stroke-width="2"/></pattern></defs>)~",
      escapeXml(hatch));
  return out;
}

// A cell's value in at most max_px: the significant digits, then without the leading zero, then
// in short scientific form; empty when none fits (a cut number such as "0.00…" reads as zero, and
// the tooltip has the value).
std::string cellValueText(double v, int digits, double max_px) {
  const std::string plain = formatSignificant(v, digits);
  std::vector<std::string> forms{plain};
  const bool negative_value = plain.starts_with("-");
  const std::string digits_only = negative_value ? plain.substr(1) : plain;
  if (digits_only.starts_with("0.")) forms.push_back(std::string(negative_value ? "-" : "") + digits_only.substr(1));  // .0019
  std::string sci = fmt::format("{:.{}e}", v, std::max(0, digits - 2));  // 1.9e-03
  const auto e = sci.find('e');
  if (e != std::string::npos) {
    std::string exponent = sci.substr(e + 1);
    const bool negative = exponent.starts_with("-");
    exponent.erase(0, exponent.find_first_not_of("+-"));
    exponent.erase(0, std::min(exponent.find_first_not_of('0'), exponent.size() - 1));
    forms.push_back(sci.substr(0, e) + "e" + (negative ? "-" : "") + exponent);  // 1.9e-3
  }
  for (const auto& f : forms) {
    if (textWidth(f, 11) <= max_px) return f;
  }
  return "";
}

// One cell: its coloured rectangle with the tooltip, and its value printed when it fits.
std::string heatCell(const HeatMapSpec& spec, const HeatLayout& l, const std::string& hatch, std::size_t r, std::size_t c) {
  const double v = heatValue(spec, r, c);
  const ColourScale& sc = l.scaleOf(r);
  const double x = l.cellX(c), y = l.cellY(r), cw = l.cw, ch = l.ch;
  const bool has = std::isfinite(v);
  std::string tip = r < spec.tooltips.size() && c < spec.tooltips[r].size() ? spec.tooltips[r][c] : "";
  if (tip.empty()) {
    tip = fmt::format("{} = {}, {} = {}: {}", spec.x_label, spec.x_categories[c], spec.y_label, spec.y_categories[r],
                      has ? formatSignificant(v, 5) : "no data");
  }
  const std::string fill = !has ? fmt::format("url(#{})", escapeXml(hatch)) : viridis(sc.colourT(v));
  std::string out = fmt::format(
      R"(<rect class="cell" data-row="{}" data-col="{}" data-value="{}" data-level="{}"{} x="{}" y="{}" width="{}" height="{}" fill="{}" stroke="#ffffff" stroke-width="1"><title>{}</title></rect>)",
      r, c, has ? formatSignificant(v, 8) : "nan", has ? formatFixed(sc.level(v), 3) : "nan",
      sc.tied(v) ? R"( data-tied="1")" : "", px(x), px(y), px(cw), px(ch), fill, escapeXml(tip));
  if (cw < 34) return out;
  const std::string ink = !has ? "#777777" : sc.colourT(v) > 0.62 ? "#111111" : "#ffffff";
  // Narrow cells get shorter text.
  const bool wide = cw >= 56;
  std::string label = r < spec.labels.size() && c < spec.labels[r].size() ? spec.labels[r][c] : "";
  if (label.empty()) label = has ? cellValueText(v, wide ? 3 : 2, cw - 4) : (wide ? "no data" : "–");
  if (label.empty()) return out;
  out += fmt::format(R"(<text x="{}" y="{}" fill="{}" pointer-events="none">{}</text>)", px(x + cw / 2),
                     px(y + ch / 2 + 4), ink, escapeXml(truncateText(label, cw - 4, 11)));
  return out;
}

// A thick outline around every cell within the resolution of its scale's best (none when the
// whole scale is within it: then nothing is better).
std::string bestOutline(const HeatMapSpec& spec, const HeatLayout& l) {
  if (!spec.outline_best) return "";
  std::string out;
  for (std::size_t r = 0; r < l.rows; ++r) {
    for (std::size_t c = 0; c < l.cols; ++c) {
      if (!l.scaleOf(r).tied(heatValue(spec, r, c))) continue;
      out += fmt::format(
          R"(<rect class="best" data-row="{}" data-col="{}" x="{}" y="{}" width="{}" height="{}" fill="none" stroke="#e8283a" stroke-width="3"/>)",
          r, c, px(l.cellX(c) + 1.5), px(l.cellY(r) + 1.5), px(l.cw - 3), px(l.ch - 3));
    }
  }
  return out;
}

// Axes: categories under the columns and beside the rows.
std::string heatMapAxes(const HeatMapSpec& spec, const HeatLayout& l) {
  const double grid_w = l.cw * static_cast<double>(l.cols);
  std::string out = R"(<g class="axis x" font-size="11" fill="#333" text-anchor="middle">)";
  for (std::size_t c = 0; c < l.cols; ++c) {
    const double x = l.ml + l.cw * (static_cast<double>(c) + 0.5);
    if (l.slant) {
      const double y = l.top + l.grid_h + 12;
      out += fmt::format(R"~(<text class="tick" x="{0}" y="{1}" text-anchor="end" transform="rotate(-{2} {0} {1})">{3}</text>)~",
                         px(x), px(y), formatFixed(kSlantDeg, 0), escapeXml(spec.x_categories[c]));
    } else {
      out += fmt::format(R"(<text class="tick" x="{}" y="{}">{}</text>)", px(x), px(l.top + l.grid_h + 16),
                         escapeXml(spec.x_categories[c]));
    }
  }
  out += fmt::format(R"(<text class="label" x="{}" y="{}" font-size="12">{}</text></g>)", px(l.ml + grid_w / 2),
                     px(l.top + l.grid_h + l.xlab_h + 20), escapeXml(spec.x_label));
  out += R"(<g class="axis y" font-size="11" fill="#333" text-anchor="end">)";
  for (std::size_t r = 0; r < l.rows; ++r) {
    out += fmt::format(R"(<text class="tick" x="{}" y="{}">{}</text>)", px(l.ml - 6),
                       px(l.top + l.grid_h - l.ch * (static_cast<double>(r) + 0.5) + 4), escapeXml(spec.y_categories[r]));
  }
  // Parameter names are long: the rows' name goes above the grid, horizontally.
  out += fmt::format(R"(<text class="label" x="12" y="{}" font-size="12" text-anchor="start">↑ {}</text></g>)",
                     px(l.top - 8), escapeXml(truncateText(spec.y_label, l.ml + grid_w - 40, 12)));
  return out;
}

// The colour bar's strips, bottom (low values) to top: the colours the cells get. One scale: in
// value space, so the band around the best shows as one colour; per-row scales: the plain ramp.
std::string colourStrips(const HeatLayout& l, double bx, double bw) {
  constexpr int kSteps = 48;
  std::string out;
  for (int i = 0; i < kSteps; ++i) {
    const double t0 = static_cast<double>(i) / kSteps, mid = t0 + 0.5 / kSteps;
    const double t = l.scales.size() > 1 || !(l.vr.span() > 0) ? (l.scales.size() > 1 ? mid : 0.5)
                                                               : l.scales[0].colourT(l.vr.lo + mid * l.vr.span());
    out += fmt::format(R"(<rect x="{}" y="{}" width="{}" height="{}" fill="{}"/>)", px(bx),
                       px(l.top + l.bar_h * (1.0 - t0 - 1.0 / kSteps)), px(bw), px(l.bar_h / kSteps + 0.6), viridis(t));
  }
  return out;
}

// The ticks beside the bar: values on one scale; per-row scales: which end is each row's best.
std::string colourTicks(const HeatMapSpec& spec, const HeatLayout& l, double bx, double bw) {
  std::string out;
  auto tick = [&](double y, const std::string& text) {
    out += fmt::format(R"(<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="#333"/>)", px(bx + bw), px(y), px(bx + bw + 4), px(y));
    out += fmt::format(R"(<text class="tick" x="{}" y="{}">{}</text>)", px(bx + bw + 7), px(y + 4), escapeXml(text));
  };
  if (spec.per_row_scale) {
    tick(l.top + (spec.higher_is_better ? 0.0 : l.bar_h), "best of its row");
    tick(l.top + (spec.higher_is_better ? l.bar_h : 0.0), "worst of its row");
    return out;
  }
  for (double v : l.bar_ticks.values) tick(l.top + l.bar_h * (1.0 - l.scaled(v)), l.barLabel(v));
  return out;
}

// The colour bar beside the grid: the scale, its ticks, which end is better, the value's name.
std::string colourBar(const HeatMapSpec& spec, const HeatLayout& l) {
  const double bx = l.ml + l.cw * static_cast<double>(l.cols) + kBarGap, bw = kBarWidth, top = l.top, bar_h = l.bar_h;
  std::string out = R"(<g class="colorbar" font-size="11" fill="#333">)";
  out += colourStrips(l, bx, bw);
  out += fmt::format(R"(<rect x="{}" y="{}" width="{}" height="{}" fill="none" stroke="#444"/>)", px(bx), px(top), px(bw),
                     px(bar_h));
  out += colourTicks(spec, l, bx, bw);
  const std::string good = spec.higher_is_better ? "better" : "worse";
  const std::string bad = spec.higher_is_better ? "worse" : "better";
  out += fmt::format(R"(<text x="{}" y="{}" font-size="10" fill="#555" text-anchor="middle">high ({})</text>)",
                     px(bx + bw / 2), px(top - 4), good);
  out += fmt::format(R"(<text x="{}" y="{}" font-size="10" fill="#555" text-anchor="middle">low ({})</text>)",
                     px(bx + bw / 2), px(top + bar_h + 13), bad);
  const double lx = bx + bw + 7 + l.tick_w + 16;
  out += fmt::format(
      R"~(<text class="label" x="{0}" y="{1}" font-size="12" text-anchor="middle" transform="rotate(-90 {0} {1})">{2}</text>)~",
      px(lx), px(top + bar_h / 2), escapeXml(truncateText(spec.value_label, bar_h + 20, 12)));
  return out + "</g>";
}

}  // namespace

std::string escapeXml(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

double niceStep(double span, int target) {
  if (!(span > 0.0) || !std::isfinite(span)) return 1.0;
  const double raw = span / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / mag;
  const double nice = f < 1.5 ? 1.0 : f < 3.0 ? 2.0 : f < 7.0 ? 5.0 : 10.0;
  return nice * mag;
}

Ticks ticksWithStep(double lo, double hi, double step) {
  Ticks t;
  t.step = step > 0.0 && std::isfinite(step) ? step : 1.0;
  t.decimals = std::max(0, static_cast<int>(-std::floor(std::log10(t.step) + 1e-9)));
  if (t.decimals > 12) t.decimals = 12;
  if (!(lo <= hi)) return t;
  const double slack = 1e-9 * t.step;
  const double first = std::ceil((lo - slack) / t.step);
  const double last = std::floor((hi + slack) / t.step);
  for (double k = first; k <= last && t.values.size() < 1000; k += 1.0) {
    const double v = k * t.step;
    t.values.push_back(std::abs(v) < 1e-12 * t.step ? 0.0 : v);
  }
  return t;
}

Ticks niceTicks(double lo, double hi, int target) { return ticksWithStep(lo, hi, niceStep(hi - lo, target)); }

std::string formatFixed(double value, int decimals) {
  if (!std::isfinite(value)) return std::isnan(value) ? "nan" : (value > 0 ? "inf" : "-inf");
  std::string s = fmt::format("{:.{}f}", value, std::max(0, decimals));
  if (s.front() == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

std::string formatSignificant(double value, int digits) {
  if (!std::isfinite(value)) return std::isnan(value) ? "nan" : (value > 0 ? "inf" : "-inf");
  if (value == 0.0) return "0";
  const double mag = std::floor(std::log10(std::abs(value)));
  if (mag < -4 || mag >= 7) return fmt::format("{:.{}e}", value, std::max(0, digits - 1));
  const int decimals = std::max(0, digits - 1 - static_cast<int>(mag));
  std::string s = formatFixed(value, decimals);
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  return s;
}

std::string viridis(double t) {
  static constexpr std::array<std::array<int, 3>, 11> kStops{{{0x44, 0x01, 0x54},
                                                               {0x48, 0x24, 0x75},
                                                               {0x41, 0x44, 0x87},
                                                               {0x35, 0x5f, 0x8d},
                                                               {0x2a, 0x78, 0x8e},
                                                               {0x21, 0x91, 0x8c},
                                                               {0x22, 0xa8, 0x84},
                                                               {0x44, 0xbf, 0x70},
                                                               {0x7a, 0xd1, 0x51},
                                                               {0xbd, 0xdf, 0x26},
                                                               {0xfd, 0xe7, 0x25}}};
  if (!std::isfinite(t)) t = 0.0;
  t = std::clamp(t, 0.0, 1.0) * 10.0;
  const int i = std::min(9, static_cast<int>(t));
  const double f = t - i;
  int rgb[3];
  for (int c = 0; c < 3; ++c) rgb[c] = static_cast<int>(std::lround(kStops[i][c] + f * (kStops[i + 1][c] - kStops[i][c])));
  return fmt::format("#{:02x}{:02x}{:02x}", rgb[0], rgb[1], rgb[2]);
}

std::string renderPlot(const PlotSpec& spec) {
  const double width = std::max(spec.width, 240);
  const auto [head_svg, head_h] = header(spec.title, spec.subtitle, legendItems(spec), width, 12);
  const PlotLayout l = layoutPlot(spec, head_h);
  const Frame& f = l.f;
  const std::string clip = spec.id.empty() ? "plot-clip" : spec.id + "-clip";
  const std::string clipped = fmt::format(R"~(clip-path="url(#{})")~", escapeXml(clip));
  std::string out = plotOpening(spec, l, clip);
  out += head_svg;
  out += fmt::format(R"(<rect class="plot-area" x="{}" y="{}" width="{}" height="{}" fill="#fcfcfc"/>)", px(f.left),
                     px(f.top), px(f.width), px(f.height));
  out += bandsSvg(spec, f, clipped);
  out += gridSvg(spec, l);
  out += shapesSvg(spec, f, clipped);
  out += hlinesSvg(spec, f, clipped);
  out += dataSvg(spec, f, clipped);
  out += markersSvg(spec, f);
  out += fmt::format(R"(<rect x="{}" y="{}" width="{}" height="{}" fill="none" stroke="#444" stroke-width="1"/>)",
                     px(f.left), px(f.top), px(f.width), px(f.height));
  out += axisTicksX(f, l.xt, spec.x, l.slant_h);
  out += axisTicksY(f, l.yt, spec.y, 16);
  out += "</svg>";
  return out;
}

std::string renderHeatMap(const HeatMapSpec& spec) {
  const HeatLayout l = layoutHeatMap(spec);
  const std::string hatch = (spec.id.empty() ? std::string("heatmap") : spec.id) + "-nodata";
  std::string out = heatMapOpening(spec, l, hatch);
  out += l.head_svg;
  out += R"(<g class="cells" font-size="11" text-anchor="middle">)";
  for (std::size_t r = 0; r < l.rows; ++r) {
    for (std::size_t c = 0; c < l.cols; ++c) out += heatCell(spec, l, hatch, r, c);
  }
  out += "</g>";
  out += fmt::format(R"(<rect x="{}" y="{}" width="{}" height="{}" fill="none" stroke="#444"/>)", px(l.ml), px(l.top),
                     px(l.cw * static_cast<double>(l.cols)), px(l.grid_h));
  out += bestOutline(spec, l);
  out += heatMapAxes(spec, l);
  out += colourBar(spec, l);
  out += "</svg>";
  return out;
}

}  // namespace carbench::report
