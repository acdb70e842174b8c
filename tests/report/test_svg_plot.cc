// The SVG plotting module: ticks, number formatting, escaping, and the structure of line plots,
// equal-axis x-y plots and heat maps.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "report/report_fixture.h"
#include "report/svg_plot.h"

namespace carbench::report {
namespace {

using testing::attr;
using testing::count;
using testing::elements;
using testing::numAttr;
using testing::openTags;
using testing::polylinePoints;

Series line(const std::string& label, std::vector<double> x, std::vector<double> y) {
  Series s;
  s.label = label;
  s.x = std::move(x);
  s.y = std::move(y);
  return s;
}

TEST(SvgPlot, NiceTicksUseOneTwoFiveStepsAndStayInsideTheRange) {
  EXPECT_DOUBLE_EQ(niceStep(1.0, 5), 0.2);
  EXPECT_DOUBLE_EQ(niceStep(10.0, 5), 2.0);
  EXPECT_DOUBLE_EQ(niceStep(0.0173, 4), 0.005);
  EXPECT_DOUBLE_EQ(niceStep(700.0, 6), 100.0);
  const Ticks t = niceTicks(-0.0071, 0.0102, 4);
  EXPECT_DOUBLE_EQ(t.step, 0.005);
  EXPECT_EQ(t.decimals, 3);
  ASSERT_EQ(t.values.size(), 4u);  // -0.005, 0, 0.005, 0.01
  EXPECT_NEAR(t.values.front(), -0.005, 1e-15);
  EXPECT_EQ(t.values[1], 0.0) << "zero is exactly zero, not -1e-19";
  EXPECT_NEAR(t.values.back(), 0.01, 1e-15);
  const Ticks u = niceTicks(0.0, 1.0, 5);
  ASSERT_EQ(u.values.size(), 6u) << "both ends are ticks when they are multiples of the step";
  EXPECT_EQ(formatFixed(u.values[3], u.decimals), "0.6");
}

TEST(SvgPlot, NumberFormatting) {
  EXPECT_EQ(formatFixed(-0.0001, 2), "0.00") << "never -0";
  EXPECT_EQ(formatFixed(-1.25, 1), "-1.2");
  EXPECT_EQ(formatSignificant(0.03), "0.03");
  EXPECT_EQ(formatSignificant(1.0), "1");
  EXPECT_EQ(formatSignificant(0.0027823), "0.002782");
  EXPECT_EQ(formatSignificant(18.2), "18.2");
  EXPECT_EQ(formatSignificant(0.0), "0");
  EXPECT_EQ(formatSignificant(std::nan("")), "nan");
  EXPECT_EQ(formatSignificant(1.5e-7, 3), "1.50e-07");
}

TEST(SvgPlot, EscapesTextAndAttributes) {
  EXPECT_EQ(escapeXml(R"(a < b & "c" > 'd')"), "a &lt; b &amp; &quot;c&quot; &gt; &#39;d&#39;");
  PlotSpec p;
  p.id = "esc";
  p.title = "lateral <error> & \"friends\"";
  p.x.label = "t < 5 [s]";
  p.y.label = "e [m]";
  p.series.push_back(line("<script>alert(1)</script>", {0, 1}, {0, 1}));
  const std::string svg = renderPlot(p);
  EXPECT_NE(svg.find("lateral &lt;error&gt; &amp; &quot;friends&quot;"), std::string::npos);
  EXPECT_NE(svg.find("t &lt; 5 [s]"), std::string::npos);
  EXPECT_EQ(svg.find("<script>"), std::string::npos) << "a label never becomes markup";
  EXPECT_EQ(svg.find("<error>"), std::string::npos);
  EXPECT_NE(svg.find("&lt;script&gt;alert(1)&lt;/script&gt;"), std::string::npos);
}

TEST(SvgPlot, LinePlotHasEveryPointAndAxesCoverTheData) {
  PlotSpec p;
  p.id = "line";
  p.title = "sine";
  p.x.label = "time [s]";
  p.y.label = "value [m]";
  Series s;
  s.label = "sin";
  for (int i = 0; i < 301; ++i) {
    s.x.push_back(i * 0.05);
    s.y.push_back(0.02 * std::sin(i * 0.05) + 0.005);
  }
  p.series.push_back(s);
  const std::string svg = renderPlot(p);
  const auto root = openTags(svg, "svg").at(0);
  EXPECT_EQ(attr(root, "class"), "plot");
  const auto lines = openTags(svg, "polyline", "class=\"series\"");
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(attr(lines[0], "data-points"), "301");
  const auto pts = polylinePoints(lines[0]);
  ASSERT_EQ(pts.size(), 301u);
  EXPECT_LE(numAttr(root, "data-x-min"), 0.0);
  EXPECT_GE(numAttr(root, "data-x-max"), 15.0);
  EXPECT_LE(numAttr(root, "data-y-min"), -0.015);
  EXPECT_GE(numAttr(root, "data-y-max"), 0.025);
  // Pixels inside the plot area: x grows with time, a higher value is drawn higher (smaller y).
  const auto area = openTags(svg, "rect", "class=\"plot-area\"").at(0);
  const double left = numAttr(area, "x"), top = numAttr(area, "y");
  for (const auto& [x, y] : pts) {
    EXPECT_GE(x, left - 0.1);
    EXPECT_LE(x, left + numAttr(area, "width") + 0.1);
    EXPECT_GE(y, top - 0.1);
    EXPECT_LE(y, top + numAttr(area, "height") + 0.1);
  }
  EXPECT_LT(pts.front().first, pts.back().first);
  // Ticks with labels on both axes, the axis labels with their units, a legend entry.
  EXPECT_GE(count(svg, "class=\"tick\""), 6u);
  EXPECT_NE(svg.find(">time [s]<"), std::string::npos);
  EXPECT_NE(svg.find(">value [m]<"), std::string::npos);
  EXPECT_NE(svg.find("class=\"legend\""), std::string::npos);
  EXPECT_NE(svg.find(">sin<"), std::string::npos);
}

TEST(SvgPlot, NonFiniteValuesBreakTheLine) {
  PlotSpec p;
  p.id = "gap";
  const double nan = std::numeric_limits<double>::quiet_NaN();
  p.series.push_back(line("gappy", {0, 1, 2, 3, 4, 5}, {0, 1, nan, 3, 4, 5}));
  const auto lines = openTags(renderPlot(p), "polyline", "class=\"series\"");
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(attr(lines[0], "data-points"), "2");
  EXPECT_EQ(attr(lines[1], "data-points"), "3");
}

TEST(SvgPlot, XYPlotHasEqualAxes) {
  // A wide, flat path and a tall one: one metre is the same number of pixels in x and y, and
  // the plotted circle stays a circle.
  for (const auto& [w, h] : {std::pair{10.0, 1.0}, std::pair{1.0, 6.0}, std::pair{3.0, 3.0}}) {
    PlotSpec p;
    p.id = "xy";
    p.equal_aspect = true;
    p.x.label = "x [m]";
    p.y.label = "y [m]";
    Series s;
    s.label = "path";
    for (int i = 0; i <= 100; ++i) {
      s.x.push_back(w * i / 100.0);
      s.y.push_back(h * std::sin(i * 0.0628));
    }
    p.series.push_back(s);
    Shape c;
    c.centre = {w / 2, 0.0};
    c.radius = 0.3;
    p.shapes.push_back(c);
    const std::string svg = renderPlot(p);
    const auto root = openTags(svg, "svg").at(0);
    const double sx = numAttr(root, "data-px-per-x"), sy = numAttr(root, "data-px-per-y");
    EXPECT_NEAR(sx, sy, 1e-6 * sx) << w << " x " << h;
    const auto area = openTags(svg, "rect", "class=\"plot-area\"").at(0);
    const double xr = numAttr(root, "data-x-max") - numAttr(root, "data-x-min");
    const double yr = numAttr(root, "data-y-max") - numAttr(root, "data-y-min");
    EXPECT_NEAR(numAttr(area, "width") / xr, numAttr(area, "height") / yr, 0.01 * sx) << "pixels per metre";
    EXPECT_LE(numAttr(root, "data-x-min"), 0.0);
    EXPECT_GE(numAttr(root, "data-x-max"), w);
    EXPECT_LE(numAttr(root, "data-y-min"), -h * 0.99);
    EXPECT_GE(numAttr(root, "data-y-max"), h * 0.99);
    const auto circles = openTags(svg, "circle", "class=\"shape\"");
    ASSERT_EQ(circles.size(), 1u);
    EXPECT_NEAR(numAttr(circles[0], "r"), 0.3 * sx, 0.1);
    // Ticks share one step on both axes.
    EXPECT_GE(count(svg, "class=\"tick\""), 4u);
  }
}

TEST(SvgPlot, HeatMapHasRowsTimesColsCellsAndAColourBar) {
  HeatMapSpec h;
  h.id = "hm";
  h.title = "lateral_rms_m [m]";
  h.x_label = "car.motor.tau_s";
  h.y_label = "controller.lookahead_gain";
  h.value_label = "lateral_rms_m [m]";
  h.x_categories = {"0.04", "0.08", "0.12"};
  h.y_categories = {"0.3", "0.5"};
  h.values = {{0.01, 0.02, 0.03}, {0.015, std::nan(""), 0.05}};
  const std::string svg = renderHeatMap(h);
  const auto root = openTags(svg, "svg").at(0);
  EXPECT_EQ(attr(root, "class"), "heatmap");
  EXPECT_EQ(attr(root, "data-rows"), "2");
  EXPECT_EQ(attr(root, "data-cols"), "3");
  const auto cells = openTags(svg, "rect", "class=\"cell\"");
  ASSERT_EQ(cells.size(), 6u);
  int empty = 0;
  for (const auto& c : cells) {
    const int r = std::stoi(attr(c, "data-row")), col = std::stoi(attr(c, "data-col"));
    const std::string v = attr(c, "data-value");
    if (v == "nan") {
      ++empty;
      EXPECT_EQ(r, 1);
      EXPECT_EQ(col, 1);
      EXPECT_NE(attr(c, "fill").find("url(#"), std::string::npos) << "an empty cell is hatched";
    } else {
      EXPECT_DOUBLE_EQ(std::stod(v), h.values[r][col]);
    }
  }
  EXPECT_EQ(empty, 1);
  // The lowest and highest values get the two ends of the colour map.
  for (const auto& c : cells) {
    if (attr(c, "data-value") == "0.01") {
      EXPECT_EQ(attr(c, "fill"), viridis(0.0));
    }
    if (attr(c, "data-value") == "0.05") {
      EXPECT_EQ(attr(c, "fill"), viridis(1.0));
    }
  }
  // Colour bar with ticks and a label, category labels on both axes.
  EXPECT_NE(svg.find("class=\"colorbar\""), std::string::npos);
  EXPECT_NE(svg.find(">0.12<"), std::string::npos);
  EXPECT_NE(svg.find(">0.5<"), std::string::npos);
  EXPECT_NE(svg.find(">car.motor.tau_s<"), std::string::npos);
  EXPECT_NE(svg.find("low (better)"), std::string::npos);
}

// The resolution band: values within it of the best share the best's colour and are all "best";
// beyond it the scale runs to the worst; a map whose cells all lie within it has no best.
TEST(SvgPlot, HeatMapResolutionBandAndPerRowScales) {
  HeatMapSpec h;
  h.x_categories = {"a", "b", "c"};
  h.y_categories = {"r0", "r1"};
  h.values = {{0.010, 0.011, 0.030}, {0.50, 0.60, 0.90}};
  h.resolution_abs = 0.002;
  std::string svg = renderHeatMap(h);
  auto cell = [&](int r, int c) { return openTags(svg, "rect", fmt::format(R"(data-row="{}" data-col="{}")", r, c)).at(0); };
  EXPECT_EQ(attr(cell(0, 0), "fill"), attr(cell(0, 1), "fill"));
  EXPECT_EQ(attr(cell(0, 1), "data-tied"), "1");
  EXPECT_EQ(attr(cell(1, 2), "fill"), viridis(1.0));
  EXPECT_EQ(count(svg, "class=\"best\""), 2u);
  // Per row: each row's own best and worst.
  h.per_row_scale = true;
  svg = renderHeatMap(h);
  EXPECT_EQ(attr(cell(0, 2), "fill"), viridis(1.0));
  EXPECT_EQ(attr(cell(1, 0), "fill"), viridis(0.0));
  EXPECT_EQ(count(svg, "class=\"best\""), 3u);  // 0.010 and 0.011; 0.50
  EXPECT_NE(svg.find("best of its row"), std::string::npos);
  // Everything within the band: one neutral colour, nothing best.
  h.per_row_scale = false;
  h.resolution_abs = 1.0;
  svg = renderHeatMap(h);
  for (const auto& c : openTags(svg, "rect", "class=\"cell\"")) EXPECT_EQ(attr(c, "fill"), viridis(0.5));
  EXPECT_EQ(count(svg, "class=\"best\""), 0u);
}

// Values in narrow cells are written whole in a shorter form, or not at all: never cut to
// "0.00…", which reads as zero (the league's 6 columns of millimetre errors did).
TEST(SvgPlot, HeatMapCellValuesAreWholeOrAbsent) {
  HeatMapSpec h;
  h.x_categories = {"pure_pursuit", "regulated_pure_pursuit", "stanley", "pid", "sliding_mode", "mpc"};
  h.y_categories = {"standard_track", "figure_eight"};
  h.values = {{0.00187, 0.00253, 0.00146, 0.00181, 0.00133, 0.00135}, {0.0321, 0.0031, 0.0049, 0.0041, 0.0031, 0.0030}};
  const std::string svg = renderHeatMap(h);
  EXPECT_EQ(svg.find("…"), std::string::npos) << "a cell value was cut";
  std::size_t written = 0;
  for (const auto& t : elements(svg, "text")) {
    if (t.find("pointer-events=\"none\"") == std::string::npos) continue;
    ++written;
    const std::string text = t.substr(t.find('>') + 1, t.rfind('<') - t.find('>') - 1);
    EXPECT_TRUE(text.find("e-3") != std::string::npos || text.find(".0") != std::string::npos || text.find("e-2") != std::string::npos)
        << text;
  }
  EXPECT_GT(written, 0u);
}

// Counts get whole-number ticks however few there are.
TEST(SvgPlot, IntegerAxisHasNoFractionalTicks) {
  PlotSpec p;
  p.x.label = "evaluation";
  p.x.integer = true;
  Series f;
  f.label = "f";
  f.x = {0, 1, 2, 3};
  f.y = {1, 2, 1, 3};
  p.series.push_back(f);
  const std::string svg = renderPlot(p);
  std::string axis;
  for (const auto& g : elements(svg, "g")) {
    if (g.find("class=\"axis x\"") != std::string::npos) axis = g;
  }
  ASSERT_FALSE(axis.empty());
  EXPECT_EQ(axis.find(">0.5<"), std::string::npos);
  EXPECT_NE(axis.find(">3<"), std::string::npos);
}

TEST(SvgPlot, ViridisEnds) {
  EXPECT_EQ(viridis(0.0), "#440154");
  EXPECT_EQ(viridis(1.0), "#fde725");
  EXPECT_EQ(viridis(2.0), "#fde725");
  EXPECT_EQ(viridis(std::nan("")), "#440154");
}

}  // namespace
}  // namespace carbench::report
