// A small SVG plotting module for the reports: line plots over time, x-y plots with equal
// axes (plan views with obstacles), and heat maps with a colour bar. Output is plain inline
// SVG (no scripts, no external fonts or images), so a report reads in any browser offline.
//
// Structure other code relies on (the tests read it back):
//   <svg class="plot" data-x-min data-x-max data-y-min data-y-max data-px-per-x data-px-per-y>
//     one <polyline class="series" data-label=... data-points=N> per finite run of a series,
//     <g class="legend">, <g class="axis x">/<g class="axis y"> with <text class="tick">
//   <svg class="heatmap" data-rows=R data-cols=C>
//     R*C <rect class="cell" data-row data-col data-value>  (data-value "nan" for an empty cell)
// Data coordinates are in the units named by the axis labels; pixels grow right and down.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace carbench::report {

// Escapes & < > " ' for XML/HTML text and attribute values.
std::string escapeXml(std::string_view text);

// Tick positions for an axis range.
struct Ticks {
  double step = 1.0;
  int decimals = 0;            // digits after the decimal point that show `step` exactly
  std::vector<double> values;  // multiples of step within [lo, hi]
};

// A "nice" step (1, 2 or 5 times a power of ten) giving about `target` intervals over `span`.
double niceStep(double span, int target);
// Ticks at multiples of `step` within [lo, hi] (inclusive, with a little slack for rounding).
Ticks ticksWithStep(double lo, double hi, double step);
// Ticks for [lo, hi] with about `target` intervals.
Ticks niceTicks(double lo, double hi, int target = 6);

// Fixed-point text with `decimals` digits; never "-0".
std::string formatFixed(double value, int decimals);
// About `digits` significant digits without trailing zeros (0.03, 1, 18.2), fixed-point for
// ordinary magnitudes, else scientific.
std::string formatSignificant(double value, int digits = 4);

struct Point {
  double x = 0.0;
  double y = 0.0;
};

// A line through (x[i], y[i]); a non-finite value breaks the line.
struct Series {
  std::string label;  // legend text; empty: not in the legend
  std::vector<double> x, y;
  std::string color = "#1f77b4";
  double width = 1.6;   // px
  std::string dash;     // SVG stroke-dasharray, e.g. "6 4"; empty: solid
  double opacity = 1.0;
  bool markers = false;  // a dot at every point (for short series such as sweep lines)
};

// A filled patch in data coordinates: a polygon, or a circle when radius > 0.
struct Shape {
  std::vector<Point> polygon;
  Point centre;
  double radius = 0.0;
  std::string fill = "#c8c8c8";
  std::string stroke = "#707070";
  std::string tooltip;  // shown on hover (<title>)
};

// A labelled point (start / end of a trajectory).
struct Marker {
  Point at;
  std::string label;  // legend text
  std::string color = "#000000";
  std::string symbol = "circle";  // "circle" | "square" | "triangle"
};

// A shaded vertical band x0..x1 over the whole height (e.g. "car standing still").
struct Band {
  double x0 = 0.0, x1 = 0.0;
  std::string label;
  std::string color = "#e8e8e8";
};

// A horizontal reference line (e.g. zero, or a criterion's limit).
struct HLine {
  double y = 0.0;
  std::string label;  // legend text; empty: not in the legend
  std::string color = "#555555";
  std::string dash = "4 3";
};

struct Axis {
  std::string label;  // with the unit, e.g. "time [s]"
  bool has_min = false, has_max = false;
  double min = 0.0, max = 0.0;           // fixed ends (else from the data, padded)
  bool include_zero = false;             // extend the range to contain 0
  std::vector<std::string> categories;   // if set: ticks at 0..n-1 with these labels
  bool integer = false;                  // counts (evaluations, indices): ticks only at whole numbers
};

struct PlotSpec {
  std::string id;        // unique within the page (clip-path ids derive from it)
  std::string title;
  std::string subtitle;  // one line under the title, smaller
  Axis x, y;
  int width = 1040;      // px, whole figure
  int height = 280;      // px, whole figure; with equal_aspect: derived from the data
  bool equal_aspect = false;  // one data unit has the same length on both axes
  int max_plot_height = 760;  // equal_aspect: the plot area never gets taller than this
  int min_plot_height = 180;
  std::vector<Band> bands;
  std::vector<Shape> shapes;
  std::string shapes_label;  // legend text for the shapes (e.g. "walls and obstacles")
  std::vector<HLine> hlines;
  std::vector<Series> series;
  std::vector<Marker> markers;
};

// An SVG line / x-y plot. Ranges cover every series, shape and marker (plus a small margin)
// unless the axis fixes them.
std::string renderPlot(const PlotSpec& spec);

struct HeatMapSpec {
  std::string id;
  std::string title;
  std::string subtitle;
  std::string x_label, y_label;  // axis names (parameters), with units
  std::string value_label;       // colour bar label, with the unit
  std::vector<std::string> x_categories;  // columns, left to right
  std::vector<std::string> y_categories;  // rows, bottom to top
  std::vector<std::vector<double>> values;  // [row][col]; NaN: no data
  std::vector<std::vector<std::string>> tooltips;  // optional, [row][col]
  std::vector<std::vector<std::string>> labels;    // optional, [row][col]: printed instead of the value
  bool higher_is_better = false;  // the colour bar says which end is good
  bool outline_best = true;       // a thick outline around the best cells (lowest, or highest)
  // Differences from the best smaller than max(resolution_abs, resolution_rel * |best|) are
  // noise (the seeds' spread, the gate's tolerance): cells that close to the best share its
  // colour and are all outlined as best; the colour scale starts beyond that band. When every
  // cell is that close, all cells get one neutral colour and none is outlined.
  double resolution_abs = 0.0;
  double resolution_rel = 0.0;
  // Each row gets its own colour scale and its own best (rows of different scenarios, whose
  // values differ by more than the columns do); the colour bar then runs from best to worst.
  bool per_row_scale = false;
  int width = 520;                // px; more when the cells need it
};

// A heat map: one coloured cell per (row, col) with its value printed in it, and a colour bar
// with ticks (perceptually uniform "viridis" scale; grey hatched cells have no data). Column
// labels that do not fit their cells are written at a slant, whole, with room made for them.
// Each cell's <rect> carries data-level (its place on the colour scale, 0 best .. 1 worst) and,
// when it is within the resolution of the best, data-tied="1"; the <svg> carries
// data-resolution (the band, or the widest band of the rows).
std::string renderHeatMap(const HeatMapSpec& spec);

// The viridis colour map at t in [0, 1] as "#rrggbb".
std::string viridis(double t);

}  // namespace carbench::report
