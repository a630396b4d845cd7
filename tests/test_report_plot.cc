// The report's SVG plotting (tools/report/src/plot): values map to the pixels they should, ticks fall on round
// numbers and decades, histograms count what they should, and what is drawn is marked as data.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <regex>
#include <stdexcept>
#include <string>
#include <vector>

#include "rmc/report/plot/colours.h"
#include "rmc/report/plot/heat_map.h"
#include "rmc/report/plot/histogram.h"
#include "rmc/report/plot/scale.h"
#include "rmc/report/plot/svg.h"
#include "rmc/report/plot/xy_chart.h"
#include "test_report_fixtures.h"

namespace rmc::plot {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::Not;

using rmc::testing::CountOccurrences;

constexpr double kPixelTolerance = 1e-9;

std::vector<double> Values(const std::vector<Tick>& ticks) {
  std::vector<double> out;
  for (const Tick& t : ticks) out.push_back(t.value);
  return out;
}

std::vector<std::string> Labels(const std::vector<Tick>& ticks) {
  std::vector<std::string> out;
  for (const Tick& t : ticks) out.push_back(t.label);
  return out;
}

TEST(ReportPlotScale, LinearMapsTheEndsAndInterpolatesBetween) {
  // y axis: 0 at the bottom pixel 300, 10 at the top pixel 50.
  const Scale y = Scale::Linear(0.0, 10.0, 300.0, 50.0);
  EXPECT_NEAR(y.ToPixel(0.0), 300.0, kPixelTolerance);
  EXPECT_NEAR(y.ToPixel(10.0), 50.0, kPixelTolerance);
  EXPECT_NEAR(y.ToPixel(2.5), 300.0 - 0.25 * 250.0, kPixelTolerance);
  // Outside the range the mapping carries on (the chart's ranges contain the data).
  EXPECT_NEAR(y.ToPixel(-2.0), 350.0, kPixelTolerance);
}

TEST(ReportPlotScale, LogMapsDecadesToEqualDistances) {
  const Scale x = Scale::Log(1e-3, 1e3, 0.0, 600.0);
  EXPECT_NEAR(x.ToPixel(1e-3), 0.0, kPixelTolerance);
  EXPECT_NEAR(x.ToPixel(1.0), 300.0, kPixelTolerance);
  EXPECT_NEAR(x.ToPixel(10.0), 400.0, kPixelTolerance);
  EXPECT_NEAR(x.ToPixel(std::sqrt(10.0)), 350.0, kPixelTolerance);
  // Zero has no place on a log axis: it is put at the low end, not at minus infinity.
  EXPECT_NEAR(x.ToPixel(0.0), 0.0, kPixelTolerance);
  EXPECT_THROW(Scale::Log(0.0, 1.0, 0.0, 1.0), std::invalid_argument);
  EXPECT_THROW(Scale::Linear(0.0, NAN, 0.0, 1.0), std::invalid_argument);
}

TEST(ReportPlotScale, LinearTicksAreOneTwoFiveSteps) {
  EXPECT_DOUBLE_EQ(NiceStep(1.0, 5), 0.2);
  EXPECT_DOUBLE_EQ(NiceStep(1000.0, 4), 200.0);  // 250 is nearer 200 than 500
  EXPECT_DOUBLE_EQ(NiceStep(7.0, 7), 1.0);
  const Scale s = Scale::Linear(-0.3, 1.05, 0.0, 100.0);
  EXPECT_THAT(Labels(s.Ticks(6)), ElementsAre("-0.2", "0.0", "0.2", "0.4", "0.6", "0.8", "1.0"));
  double low = -173.0, high = 231.0;
  WidenToNiceRange(&low, &high, 6);
  EXPECT_DOUBLE_EQ(low, -200.0);  // step 50
  EXPECT_DOUBLE_EQ(high, 250.0);
}

TEST(ReportPlotScale, LogTicksAreDecadesThinnedOverManyDecades) {
  EXPECT_THAT(Values(Scale::Log(1.0, 1e4, 0.0, 1.0).Ticks(6)), ElementsAre(1.0, 10.0, 100.0, 1e3, 1e4));
  // Over two decades or less 2 and 5 times each power of ten are ticked too.
  EXPECT_THAT(Values(Scale::Log(1.0, 100.0, 0.0, 1.0).Ticks(6)), ElementsAre(1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0));
  // Twenty decades (a singular value spectrum): every fourth power of ten, on multiples of four.
  const std::vector<Tick> ticks = Scale::Log(1e-17, 10.0, 0.0, 1.0).Ticks(6);
  EXPECT_THAT(Values(ticks), ElementsAre(1e-16, 1e-12, 1e-8, 1e-4, 1.0));
  EXPECT_EQ(ticks.front().label, "1e-16");
  double low = 0.037, high = 2.5e3;
  WidenToDecades(&low, &high);
  EXPECT_DOUBLE_EQ(low, 0.01);
  EXPECT_DOUBLE_EQ(high, 1e4);
}

TEST(ReportPlotSvg, EscapesTextAndWritesShortCoordinates) {
  EXPECT_EQ(EscapeXml("a < b & \"c\" > d"), "a &lt; b &amp; &quot;c&quot; &gt; d");
  EXPECT_EQ(Px(12.3456), "12.35");
  EXPECT_EQ(Px(-0.001), "0");
  EXPECT_EQ(Px(40.0), "40");
  EXPECT_EQ(Px(1e300), "10000000");
  Svg svg(100, 50);
  svg.Circle(10, 20, 3, "#f00", Layer::kMark, "x < 1");
  svg.Text(5, 5, "<label>", TextStyle{});
  const std::string text = svg.Finish();
  EXPECT_THAT(text, HasSubstr("<circle class=\"mark\" cx=\"10\" cy=\"20\" r=\"3\" fill=\"#f00\"><title>x &lt; 1"));
  EXPECT_THAT(text, HasSubstr("&lt;label&gt;"));
  EXPECT_THAT(text, Not(HasSubstr("<label>")));
}

// A scatter point is drawn where the chart's own scales put it, and those put the data range on the plot area.
TEST(ReportPlotChart, APointIsDrawnAtItsPixel) {
  XYChart chart("t", Axis{"x [m]", false, 0.0, 10.0, {}}, Axis{"y [um]", false, 0.0, 100.0, {}}, 400, 300);
  chart.AddScatter("points", "#123456", {{2.5, 40.0}});
  const Scale x = chart.XScale(), y = chart.YScale();
  EXPECT_NEAR(x.ToPixel(0.0), chart.PlotLeft(), kPixelTolerance);
  EXPECT_NEAR(x.ToPixel(10.0), chart.PlotRight(), kPixelTolerance);
  EXPECT_NEAR(y.ToPixel(0.0), chart.PlotBottom(), kPixelTolerance);
  EXPECT_NEAR(y.ToPixel(100.0), chart.PlotTop(), kPixelTolerance);
  const double px = chart.PlotLeft() + 0.25 * (chart.PlotRight() - chart.PlotLeft());
  const double py = chart.PlotBottom() - 0.4 * (chart.PlotBottom() - chart.PlotTop());
  const std::string svg = chart.ToSvg();
  EXPECT_THAT(svg,
              HasSubstr("<circle class=\"mark\" cx=\"" + Px(px) + "\" cy=\"" + Px(py) + "\" r=\"3\" fill=\"#123456\""));
  // Axis labels with their units, tick labels, the legend.
  EXPECT_THAT(svg, HasSubstr(">x [m]</text>"));
  EXPECT_THAT(svg, HasSubstr(">y [um]</text>"));
  EXPECT_THAT(svg, HasSubstr(">40</text>"));
  EXPECT_THAT(svg, HasSubstr(">points</text>"));
}

TEST(ReportPlotChart, RangesFollowTheDataAndSkipWhatALogAxisCannotShow) {
  XYChart chart("t", Axis{"i", false, {}, {}, {}}, Axis{"s (log)", true, {}, {}, {}});
  chart.AddScatter("", "#000", {{1, 2.5}, {2, 0.03}, {3, 0.0}, {4, NAN}});
  chart.AddHorizontalLine("cut-off", "#f00", 2e-10);
  const Scale y = chart.YScale();
  EXPECT_DOUBLE_EQ(y.low(), 1e-10);  // the cut-off line counts, widened to its decade
  EXPECT_DOUBLE_EQ(y.high(), 10.0);
  const Scale x = chart.XScale();
  EXPECT_DOUBLE_EQ(x.low(), 1.0);
  EXPECT_DOUBLE_EQ(x.high(), 4.0);
  // The zero and the NaN are not drawn; the two others and the dashed line are.
  const std::string svg = chart.ToSvg();
  EXPECT_EQ(CountOccurrences(svg, "<circle class=\"mark\""), 2);
  EXPECT_EQ(CountOccurrences(svg, "<line class=\"mark\""), 1);
  EXPECT_THAT(svg, HasSubstr("stroke-dasharray"));
}

TEST(ReportPlotChart, EqualAspectGivesBothAxesTheSamePixelsPerUnit) {
  XYChart chart("t", Axis{"x [mm]", false, {}, {}, {}}, Axis{"y [mm]", false, {}, {}, {}}, 600, 400);
  chart.SetEqualAspect();
  chart.AddLine("", "#000", {{0, 0}, {1000, 10}});
  const Scale x = chart.XScale(), y = chart.YScale();
  const double x_per_unit = (x.ToPixel(1.0) - x.ToPixel(0.0));
  const double y_per_unit = (y.ToPixel(0.0) - y.ToPixel(1.0));
  EXPECT_NEAR(x_per_unit, y_per_unit, 1e-12);
  EXPECT_LE(x.low(), 0.0);
  EXPECT_GE(x.high(), 1000.0);
}

TEST(ReportPlotChart, CategoriesAreTickedByName) {
  XYChart chart("t", Axis{"parameter", false, {}, {}, {"d[1]", "a[1]", "alpha[1]"}},
                Axis{"dev [um]", false, {}, {}, {}});
  chart.AddErrorBars("identified", "#00f", {{1.0, 5.0}}, {2.0});
  const Scale x = chart.XScale();
  EXPECT_DOUBLE_EQ(x.low(), -0.5);
  EXPECT_DOUBLE_EQ(x.high(), 2.5);
  const std::string svg = chart.ToSvg();
  for (const char* name : {">d[1]<", ">a[1]<", ">alpha[1]<"}) EXPECT_THAT(svg, HasSubstr(name));
  // The bar spans 5 +- 2: both its ends are inside the y range.
  const Scale y = chart.YScale();
  EXPECT_LE(y.low(), 3.0);
  EXPECT_GE(y.high(), 7.0);
  // Bar, two caps, the centre point.
  EXPECT_EQ(CountOccurrences(svg, "class=\"mark\""), 4);
}

TEST(ReportPlotHistogram, CountsEveryValueInItsBin) {
  const Histogram h = MakeHistogram({-1.0, -0.5, 0.0, 0.1, 0.99, 1.0, 3.0, NAN}, -1.0, 1.0, 4);
  // Bins [-1, -0.5), [-0.5, 0), [0, 0.5), [0.5, 1]: the upper edge belongs to the last bin.
  EXPECT_THAT(h.counts, ElementsAre(1, 1, 2, 2));
  EXPECT_EQ(h.outside, 2);
  EXPECT_DOUBLE_EQ(h.bin_width, 0.5);
  const std::vector<Bar> bars = HistogramBars(h);
  ASSERT_EQ(bars.size(), 4u);
  EXPECT_DOUBLE_EQ(bars[2].x_low, 0.0);
  EXPECT_DOUBLE_EQ(bars[2].x_high, 0.5);
  EXPECT_DOUBLE_EQ(bars[2].y_high, 2.0);
  EXPECT_THROW(MakeHistogram({}, 1.0, 1.0, 3), std::invalid_argument);
}

TEST(ReportPlotHeatMap, OneCellPerEntryColouredByValue) {
  Eigen::MatrixXd m(2, 2);
  m << 1.0, -0.5, -0.5, 1.0;
  const std::string svg = HeatMapSvg("c", {"a", "b"}, m);
  EXPECT_EQ(CountOccurrences(svg, "<rect class=\"mark\""), 4);
  EXPECT_EQ(CountOccurrences(svg, "fill=\"" + DivergingColour(1.0) + "\""), 2);
  EXPECT_THAT(svg, HasSubstr("a / b: -0.500"));
  EXPECT_EQ(DivergingColour(0.0), "#ffffff");
  EXPECT_EQ(DivergingColour(1.0), "#b2182b");
  EXPECT_EQ(DivergingColour(-7.0), "#2166ac");  // clamped to -1
  EXPECT_THROW(HeatMapSvg("c", {"a"}, m), std::invalid_argument);
}

}  // namespace
}  // namespace rmc::plot
