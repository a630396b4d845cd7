#include "rmc/report/plot/svg.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace rmc::plot {
namespace {

const char* ClassOf(Layer layer) { return layer == Layer::kMark ? "mark" : "frame"; }

std::string StrokeAttributes(const Stroke& stroke) {
  std::string out = " stroke=\"" + EscapeXml(stroke.colour) + "\" stroke-width=\"" + Px(stroke.width_px) + "\"";
  if (stroke.dashed) out += " stroke-dasharray=\"6 4\"";
  return out;
}

// A <title> child: the browser shows it when the pointer rests on the element (no JavaScript needed).
std::string Tooltip(const std::string& tooltip) {
  return tooltip.empty() ? "" : "<title>" + EscapeXml(tooltip) + "</title>";
}

}  // namespace

std::string EscapeXml(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string Px(double value) {
  if (!std::isfinite(value)) return "0";
  // Far outside any drawing, and short enough for the buffer: a value the data put off the page stays off it.
  constexpr double kFarOff = 1e7;
  value = std::clamp(value, -kFarOff, kFarOff);
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, "%.2f", value);
  std::string text = buffer;
  if (text == "-0.00") text = "0.00";
  // Trailing zeros only make the document longer.
  while (!text.empty() && text.back() == '0') text.pop_back();
  if (!text.empty() && text.back() == '.') text.pop_back();
  return text;
}

Svg::Svg(double width_px, double height_px) : width_px_(width_px), height_px_(height_px) {}

void Svg::Line(double x1, double y1, double x2, double y2, const Stroke& stroke, Layer layer) {
  body_ += "<line class=\"" + std::string(ClassOf(layer)) + "\" x1=\"" + Px(x1) + "\" y1=\"" + Px(y1) + "\" x2=\"" +
           Px(x2) + "\" y2=\"" + Px(y2) + "\"" + StrokeAttributes(stroke) + "/>\n";
}

void Svg::Polyline(const std::vector<std::pair<double, double>>& points, const Stroke& stroke, Layer layer) {
  if (points.empty()) return;
  std::string list;
  for (const auto& [x, y] : points) list += (list.empty() ? "" : " ") + Px(x) + "," + Px(y);
  body_ += "<polyline class=\"" + std::string(ClassOf(layer)) + "\" points=\"" + list + "\" fill=\"none\"" +
           StrokeAttributes(stroke) + " stroke-linejoin=\"round\"/>\n";
}

void Svg::Circle(double cx, double cy, double r, const std::string& fill, Layer layer, const std::string& tooltip) {
  body_ += "<circle class=\"" + std::string(ClassOf(layer)) + "\" cx=\"" + Px(cx) + "\" cy=\"" + Px(cy) + "\" r=\"" +
           Px(r) + "\" fill=\"" + EscapeXml(fill) + "\">" + Tooltip(tooltip) + "</circle>\n";
}

void Svg::Ring(double cx, double cy, double r, const Stroke& stroke, Layer layer) {
  body_ += "<circle class=\"" + std::string(ClassOf(layer)) + "\" cx=\"" + Px(cx) + "\" cy=\"" + Px(cy) + "\" r=\"" +
           Px(r) + "\" fill=\"none\"" + StrokeAttributes(stroke) + "/>\n";
}

void Svg::Rect(double x, double y, double width, double height, const std::string& fill, Layer layer,
               const std::string& tooltip, double opacity) {
  body_ += "<rect class=\"" + std::string(ClassOf(layer)) + "\" x=\"" + Px(x) + "\" y=\"" + Px(y) + "\" width=\"" +
           Px(width) + "\" height=\"" + Px(height) + "\" fill=\"" + EscapeXml(fill) + "\"";
  if (opacity < 1.0) body_ += " fill-opacity=\"" + Px(opacity) + "\"";
  body_ += ">" + Tooltip(tooltip) + "</rect>\n";
}

void Svg::Text(double x, double y, const std::string& text, const TextStyle& style) {
  const char* anchor = style.anchor == Anchor::kStart ? "start" : style.anchor == Anchor::kMiddle ? "middle" : "end";
  body_ += "<text class=\"frame\" x=\"" + Px(x) + "\" y=\"" + Px(y) + "\" font-size=\"" + Px(style.size_px) +
           "\" text-anchor=\"" + anchor + "\" fill=\"" + EscapeXml(style.colour) + "\"";
  if (style.bold) body_ += " font-weight=\"bold\"";
  if (style.rotate_deg != 0.0) {
    body_ += " transform=\"rotate(" + Px(style.rotate_deg) + " " + Px(x) + " " + Px(y) + ")\"";
  }
  body_ += ">" + EscapeXml(text) + "</text>\n";
}

std::string Svg::Finish() const {
  return "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + Px(width_px_) + "\" height=\"" + Px(height_px_) +
         "\" viewBox=\"0 0 " + Px(width_px_) + " " + Px(height_px_) +
         "\" font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\">\n" + body_ + "</svg>\n";
}

}  // namespace rmc::plot
