// An SVG document built element by element: the one place that knows SVG's syntax and escaping. Coordinates are
// pixels, y downwards (SVG's own). Every element that draws data carries class "mark", every other (axes, ticks,
// labels, legend) class "frame", so that a reader (the report's Chromium test, a person with the browser's
// inspector) can tell a plot that shows its data from an empty frame.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace rmc::plot {

struct Stroke {
  std::string colour = "#000";
  double width_px = 1.0;
  bool dashed = false;
};

enum class Anchor { kStart, kMiddle, kEnd };

struct TextStyle {
  double size_px = 12.0;
  Anchor anchor = Anchor::kStart;
  double rotate_deg = 0.0;  // about the text's anchor point; -90 reads bottom to top
  bool bold = false;
  std::string colour = "#222";
};

// Which kind of element: data, or the frame around it.
enum class Layer { kMark, kFrame };

class Svg {
 public:
  Svg(double width_px, double height_px);

  double width_px() const { return width_px_; }
  double height_px() const { return height_px_; }

  void Line(double x1, double y1, double x2, double y2, const Stroke& stroke, Layer layer);
  void Polyline(const std::vector<std::pair<double, double>>& points, const Stroke& stroke, Layer layer);
  void Circle(double cx, double cy, double r, const std::string& fill, Layer layer, const std::string& tooltip = "");
  // An unfilled marker (a reference value beside an estimate).
  void Ring(double cx, double cy, double r, const Stroke& stroke, Layer layer);
  void Rect(double x, double y, double width, double height, const std::string& fill, Layer layer,
            const std::string& tooltip = "", double opacity = 1.0);
  void Text(double x, double y, const std::string& text, const TextStyle& style);

  // The whole document, <svg ...> to </svg>, ready to be inlined into HTML.
  std::string Finish() const;

 private:
  double width_px_;
  double height_px_;
  std::string body_;
};

// Text with &, <, >, " escaped for XML content and attributes.
std::string EscapeXml(const std::string& text);

// A coordinate as SVG text: two decimals (a hundredth of a pixel), no exponent, "-0" written as "0"; clamped to
// +-1e7 px, NaN and infinity written as 0.
std::string Px(double value);

}  // namespace rmc::plot
