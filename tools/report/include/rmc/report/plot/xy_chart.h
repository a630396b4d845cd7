// A chart on x-y axes: a title, axes with ticks and labelled units, a legend, and data drawn as lines, points,
// error bars, bars and dashed reference lines. Ranges follow the data (widened to whole ticks) unless given.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "rmc/report/plot/scale.h"

namespace rmc::plot {

class Svg;

struct Axis {
  std::string label;  // with its unit: "deviation [um]"
  bool log = false;
  std::optional<double> min, max;
  // Categorical axis: value k is category k (0-based), ticked and labelled by name.
  std::vector<std::string> categories;
};

struct Point {
  double x = 0.0, y = 0.0;
};

// A bar from (x_low, y_low) to (x_high, y_high); on a log y axis y_low <= 0 means "from the axis' bottom".
struct Bar {
  double x_low = 0.0, x_high = 0.0;
  double y_low = 0.0, y_high = 0.0;
  std::string tooltip;
};

class XYChart {
 public:
  XYChart(std::string title, Axis x, Axis y, double width_px = 640, double height_px = 380);

  // The same pixels per unit on both axes (a drawing of geometry): the shorter range is widened about its middle.
  void SetEqualAspect() { equal_aspect_ = true; }

  // An empty name leaves the series out of the legend.
  void AddLine(const std::string& name, const std::string& colour, std::vector<Point> points, bool dashed = false,
               double width_px = 1.5);
  void AddScatter(const std::string& name, const std::string& colour, std::vector<Point> points,
                  double radius_px = 3.0, std::vector<std::string> tooltips = {});
  // Unfilled circles: a reference value beside an estimate.
  void AddRings(const std::string& name, const std::string& colour, std::vector<Point> points, double radius_px = 4.0);
  // A vertical bar of +-half_width about each centre, with caps, and the centre as a point.
  void AddErrorBars(const std::string& name, const std::string& colour, std::vector<Point> centres,
                    std::vector<double> half_widths);
  void AddBars(const std::string& name, const std::string& colour, std::vector<Bar> bars, double opacity = 1.0);
  // A dashed line across the whole plot at y (a threshold, a repeatability), named in the legend.
  void AddHorizontalLine(const std::string& name, const std::string& colour, double y);

  std::string ToSvg() const;

  // The mappings ToSvg draws with (for tests, and to place annotations).
  Scale XScale() const;
  Scale YScale() const;
  // The plot area in pixels.
  double PlotLeft() const { return margin_left_; }
  double PlotRight() const { return width_px_ - margin_right_; }
  double PlotTop() const { return margin_top_; }
  double PlotBottom() const;

 private:
  enum class Kind { kLine, kScatter, kRings, kErrorBars, kBars, kHorizontalLine };
  struct Series {
    Kind kind;
    std::string name;
    std::string colour;
    std::vector<Point> points;
    std::vector<double> half_widths;
    std::vector<Bar> bars;
    std::vector<std::string> tooltips;
    bool dashed = false;
    double size_px = 1.5;
    double opacity = 1.0;
  };

  void DataRange(bool x_axis, double* low, double* high) const;
  void Ranges(double* x_low, double* x_high, double* y_low, double* y_high) const;
  void DrawAxes(Svg& svg, const Scale& x, const Scale& y) const;
  void DrawSeries(Svg& svg, const Scale& x, const Scale& y, const Series& s) const;
  void DrawLegend(Svg& svg) const;

  std::string title_;
  Axis x_axis_, y_axis_;
  double width_px_, height_px_;
  double margin_left_ = 72.0, margin_right_ = 16.0, margin_top_ = 52.0, margin_bottom_ = 48.0;
  bool equal_aspect_ = false;
  std::vector<Series> series_;
};

}  // namespace rmc::plot
