#include "rmc/report/plot/xy_chart.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "rmc/report/plot/svg.h"

namespace rmc::plot {
namespace {

constexpr double kCategoryLabelRoomPx = 90.0;  // below the axis at most, for category names written at -60 deg
constexpr double kLegendRowPx = 16.0;

bool Usable(double value, bool log) { return std::isfinite(value) && (!log || value > 0.0); }

}  // namespace

XYChart::XYChart(std::string title, Axis x, Axis y, double width_px, double height_px)
    : title_(std::move(title)), x_axis_(std::move(x)), y_axis_(std::move(y)), width_px_(width_px),
      height_px_(height_px) {}

double XYChart::PlotBottom() const {
  // Category names are written at -60 deg: their room below the axis grows with the longest (about 5.5 px per
  // character at 10 px, times sin 60 deg), up to kCategoryLabelRoomPx.
  size_t longest = 0;
  for (const std::string& name : x_axis_.categories) longest = std::max(longest, name.size());
  const double room = x_axis_.categories.empty() ? 0.0
                                                 : std::min(kCategoryLabelRoomPx, 4.8 * static_cast<double>(longest));
  return height_px_ - margin_bottom_ - room;
}

void XYChart::AddLine(const std::string& name, const std::string& colour, std::vector<Point> points, bool dashed,
                      double width_px) {
  Series s{Kind::kLine, name, colour, std::move(points), {}, {}, {}};
  s.dashed = dashed;
  s.size_px = width_px;
  series_.push_back(std::move(s));
}

void XYChart::AddScatter(const std::string& name, const std::string& colour, std::vector<Point> points,
                         double radius_px, std::vector<std::string> tooltips) {
  Series s{Kind::kScatter, name, colour, std::move(points), {}, {}, std::move(tooltips)};
  s.size_px = radius_px;
  series_.push_back(std::move(s));
}

void XYChart::AddRings(const std::string& name, const std::string& colour, std::vector<Point> points,
                       double radius_px) {
  Series s{Kind::kRings, name, colour, std::move(points), {}, {}, {}};
  s.size_px = radius_px;
  series_.push_back(std::move(s));
}

void XYChart::AddErrorBars(const std::string& name, const std::string& colour, std::vector<Point> centres,
                           std::vector<double> half_widths) {
  half_widths.resize(centres.size(), 0.0);
  series_.push_back({Kind::kErrorBars, name, colour, std::move(centres), std::move(half_widths), {}, {}});
}

void XYChart::AddBars(const std::string& name, const std::string& colour, std::vector<Bar> bars, double opacity) {
  Series s{Kind::kBars, name, colour, {}, {}, std::move(bars), {}};
  s.opacity = opacity;
  series_.push_back(std::move(s));
}

void XYChart::AddHorizontalLine(const std::string& name, const std::string& colour, double y) {
  Series s{Kind::kHorizontalLine, name, colour, {{std::numeric_limits<double>::quiet_NaN(), y}}, {}, {}, {}};
  s.dashed = true;
  series_.push_back(std::move(s));
}

// The extent of everything drawn along one axis; NaN and, on a log axis, values <= 0 do not count.
void XYChart::DataRange(bool x_axis, double* low, double* high) const {
  const bool log = x_axis ? x_axis_.log : y_axis_.log;
  *low = std::numeric_limits<double>::infinity();
  *high = -std::numeric_limits<double>::infinity();
  auto add = [&](double value) {
    if (!Usable(value, log)) return;
    *low = std::min(*low, value);
    *high = std::max(*high, value);
  };
  for (const Series& s : series_) {
    for (size_t k = 0; k < s.points.size(); ++k) {
      const double value = x_axis ? s.points[k].x : s.points[k].y;
      const double half = k < s.half_widths.size() && !x_axis ? s.half_widths[k] : 0.0;
      add(value - half);
      add(value + half);
    }
    for (const Bar& b : s.bars) {
      add(x_axis ? b.x_low : b.y_low);
      add(x_axis ? b.x_high : b.y_high);
    }
  }
}

void XYChart::Ranges(double* x_low, double* x_high, double* y_low, double* y_high) const {
  auto one = [&](const Axis& axis, bool x, double* low, double* high) {
    if (!axis.categories.empty()) {
      *low = -0.5;
      *high = static_cast<double>(axis.categories.size()) - 0.5;
      return;
    }
    DataRange(x, low, high);
    if (!std::isfinite(*low)) {  // nothing to show: a unit range (a decade on a log axis)
      *low = axis.log ? 1.0 : 0.0;
      *high = axis.log ? 10.0 : 1.0;
    }
    if (axis.log) {
      WidenToDecades(low, high);
    } else {
      WidenToNiceRange(low, high, 6);
    }
    if (axis.min) *low = *axis.min;
    if (axis.max) *high = *axis.max;
  };
  one(x_axis_, true, x_low, x_high);
  one(y_axis_, false, y_low, y_high);
  if (!equal_aspect_ || x_axis_.log || y_axis_.log) return;
  const double width = PlotRight() - PlotLeft(), height = PlotBottom() - PlotTop();
  const double per_unit = std::min(width / (*x_high - *x_low), height / (*y_high - *y_low));
  auto widen = [](double* low, double* high, double span) {
    const double middle = 0.5 * (*low + *high);
    *low = middle - 0.5 * span;
    *high = middle + 0.5 * span;
  };
  widen(x_low, x_high, width / per_unit);
  widen(y_low, y_high, height / per_unit);
}

Scale XYChart::XScale() const {
  double xl, xh, yl, yh;
  Ranges(&xl, &xh, &yl, &yh);
  return x_axis_.log ? Scale::Log(xl, xh, PlotLeft(), PlotRight()) : Scale::Linear(xl, xh, PlotLeft(), PlotRight());
}

Scale XYChart::YScale() const {
  double xl, xh, yl, yh;
  Ranges(&xl, &xh, &yl, &yh);
  return y_axis_.log ? Scale::Log(yl, yh, PlotBottom(), PlotTop()) : Scale::Linear(yl, yh, PlotBottom(), PlotTop());
}

void XYChart::DrawAxes(Svg& svg, const Scale& x, const Scale& y) const {
  const Stroke axis{"#444", 1.0, false};
  const Stroke grid{"#e4e4e4", 1.0, false};
  const double left = PlotLeft(), right = PlotRight(), top = PlotTop(), bottom = PlotBottom();
  // Grid first, so that the data are drawn over it.
  std::vector<Tick> x_ticks;
  if (x_axis_.categories.empty()) {
    x_ticks = x.Ticks(7);
  } else {
    for (size_t k = 0; k < x_axis_.categories.size(); ++k) {
      x_ticks.push_back({static_cast<double>(k), x_axis_.categories[k]});
    }
  }
  const std::vector<Tick> y_ticks = y.Ticks(6);
  for (const Tick& t : x_ticks) svg.Line(x.ToPixel(t.value), top, x.ToPixel(t.value), bottom, grid, Layer::kFrame);
  for (const Tick& t : y_ticks) svg.Line(left, y.ToPixel(t.value), right, y.ToPixel(t.value), grid, Layer::kFrame);
  svg.Line(left, bottom, right, bottom, axis, Layer::kFrame);
  svg.Line(left, top, left, bottom, axis, Layer::kFrame);
  TextStyle tick_text;
  tick_text.size_px = 11.0;
  for (const Tick& t : x_ticks) {
    const double px = x.ToPixel(t.value);
    svg.Line(px, bottom, px, bottom + 4.0, axis, Layer::kFrame);
    TextStyle style = tick_text;
    if (x_axis_.categories.empty()) {
      style.anchor = Anchor::kMiddle;
      svg.Text(px, bottom + 16.0, t.label, style);
    } else {
      style.anchor = Anchor::kEnd;
      style.rotate_deg = -60.0;
      style.size_px = 10.0;
      svg.Text(px + 3.0, bottom + 8.0, t.label, style);
    }
  }
  for (const Tick& t : y_ticks) {
    const double py = y.ToPixel(t.value);
    svg.Line(left - 4.0, py, left, py, axis, Layer::kFrame);
    TextStyle style = tick_text;
    style.anchor = Anchor::kEnd;
    svg.Text(left - 6.0, py + 4.0, t.label, style);
  }
  TextStyle label;
  label.anchor = Anchor::kMiddle;
  label.size_px = 12.0;
  svg.Text(0.5 * (left + right), height_px_ - 10.0, x_axis_.label, label);
  label.rotate_deg = -90.0;
  svg.Text(16.0, 0.5 * (top + bottom), y_axis_.label, label);
  TextStyle title;
  title.size_px = 14.0;
  title.bold = true;
  svg.Text(left, 18.0, title_, title);
}

void XYChart::DrawSeries(Svg& svg, const Scale& x, const Scale& y, const Series& s) const {
  const Stroke stroke{s.colour, s.size_px, s.dashed};
  const bool x_log = x_axis_.log, y_log = y_axis_.log;
  auto usable = [&](const Point& p) { return Usable(p.x, x_log) && Usable(p.y, y_log); };
  switch (s.kind) {
    case Kind::kLine: {
      // A gap (NaN) splits the line: a missing value is not drawn as if it were there.
      std::vector<std::pair<double, double>> run;
      for (const Point& p : s.points) {
        if (!usable(p)) {
          svg.Polyline(run, stroke, Layer::kMark);
          run.clear();
          continue;
        }
        run.emplace_back(x.ToPixel(p.x), y.ToPixel(p.y));
      }
      svg.Polyline(run, stroke, Layer::kMark);
      break;
    }
    case Kind::kScatter:
      for (size_t k = 0; k < s.points.size(); ++k) {
        if (!usable(s.points[k])) continue;
        svg.Circle(x.ToPixel(s.points[k].x), y.ToPixel(s.points[k].y), s.size_px, s.colour, Layer::kMark,
                   k < s.tooltips.size() ? s.tooltips[k] : "");
      }
      break;
    case Kind::kRings:
      for (const Point& p : s.points) {
        if (usable(p)) svg.Ring(x.ToPixel(p.x), y.ToPixel(p.y), s.size_px, {s.colour, 1.5, false}, Layer::kMark);
      }
      break;
    case Kind::kErrorBars:
      for (size_t k = 0; k < s.points.size(); ++k) {
        const Point& p = s.points[k];
        if (!usable(p)) continue;
        const double px = x.ToPixel(p.x);
        const double low = y.ToPixel(p.y - s.half_widths[k]), high = y.ToPixel(p.y + s.half_widths[k]);
        svg.Line(px, low, px, high, {s.colour, 1.5, false}, Layer::kMark);
        svg.Line(px - 3.0, low, px + 3.0, low, {s.colour, 1.0, false}, Layer::kMark);
        svg.Line(px - 3.0, high, px + 3.0, high, {s.colour, 1.0, false}, Layer::kMark);
        svg.Circle(px, y.ToPixel(p.y), 2.5, s.colour, Layer::kMark);
      }
      break;
    case Kind::kBars:
      for (const Bar& b : s.bars) {
        if (!Usable(b.y_high, y_log) || !std::isfinite(b.x_low) || !std::isfinite(b.x_high)) continue;
        const double base = y_log && !(b.y_low > 0.0) ? PlotBottom() : y.ToPixel(b.y_low);
        const double x0 = x.ToPixel(b.x_low), x1 = x.ToPixel(b.x_high), y1 = y.ToPixel(b.y_high);
        svg.Rect(std::min(x0, x1), std::min(base, y1), std::abs(x1 - x0), std::abs(y1 - base), s.colour,
                 Layer::kMark, b.tooltip, s.opacity);
      }
      break;
    case Kind::kHorizontalLine: {
      const double value = s.points.front().y;
      if (!Usable(value, y_log)) break;
      svg.Line(PlotLeft(), y.ToPixel(value), PlotRight(), y.ToPixel(value), {s.colour, 1.5, true}, Layer::kMark);
      break;
    }
  }
}

void XYChart::DrawLegend(Svg& svg) const {
  double x = PlotLeft();
  double row = 36.0;
  TextStyle text;
  text.size_px = 11.0;
  for (const Series& s : series_) {
    if (s.name.empty()) continue;
    // About 6.2 px per character at 11 px: wrap to a second row rather than run off the chart.
    const double width = 26.0 + 6.2 * static_cast<double>(s.name.size());
    if (x + width > PlotRight() && x > PlotLeft()) {
      x = PlotLeft();
      row += kLegendRowPx;
    }
    if (s.kind == Kind::kScatter || s.kind == Kind::kErrorBars) {
      svg.Circle(x + 7.0, row - 4.0, 3.5, s.colour, Layer::kFrame);
    } else if (s.kind == Kind::kRings) {
      svg.Ring(x + 7.0, row - 4.0, 3.5, {s.colour, 1.5, false}, Layer::kFrame);
    } else if (s.kind == Kind::kBars) {
      svg.Rect(x + 1.0, row - 9.0, 12.0, 9.0, s.colour, Layer::kFrame, "", s.opacity);
    } else {
      svg.Line(x, row - 4.0, x + 16.0, row - 4.0, {s.colour, 2.0, s.dashed}, Layer::kFrame);
    }
    svg.Text(x + 20.0, row, s.name, text);
    x += width;
  }
}

std::string XYChart::ToSvg() const {
  Svg svg(width_px_, height_px_);
  const Scale x = XScale(), y = YScale();
  DrawAxes(svg, x, y);
  for (const Series& s : series_) DrawSeries(svg, x, y, s);
  DrawLegend(svg);
  return svg.Finish();
}

}  // namespace rmc::plot
