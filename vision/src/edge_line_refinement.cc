#include "edge_line_refinement.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

namespace rmc::vision::detail {

namespace {

constexpr double kHalfWindowPx = 10.0;
constexpr double kStationStepPx = 6.0;
constexpr int kMinStations = 12;

// Bilinear grey level at p, nullopt outside the image.
std::optional<double> GreyAt(const cv::Mat& image, const Eigen::Vector2d& p) {
  const double u = std::floor(p.x()), v = std::floor(p.y());
  if (u < 0.0 || v < 0.0 || u + 1.0 >= image.cols || v + 1.0 >= image.rows) return std::nullopt;
  const double fu = p.x() - u, fv = p.y() - v;
  const int iu = static_cast<int>(u), iv = static_cast<int>(v);
  const unsigned char* r0 = image.ptr<unsigned char>(iv);
  const unsigned char* r1 = image.ptr<unsigned char>(iv + 1);
  return (1.0 - fv) * ((1.0 - fu) * r0[iu] + fu * r0[iu + 1]) + fv * ((1.0 - fu) * r1[iu] + fu * r1[iu + 1]);
}

// Where the edge crosses the scanline through frame.Point(a, b) along `across`: b of the centroid of the rise
// towards the body, or nullopt when the scanline leaves the image or shows no step of min_step_grey.
std::optional<double> StepOnScanline(const cv::Mat& image, const RulerInImage& frame, double a, bool body_brighter,
                                     double min_step_grey) {
  constexpr int kSamples = 2 * static_cast<int>(kHalfWindowPx) + 1;
  double grey[kSamples];
  for (int k = 0; k < kSamples; ++k) {
    const std::optional<double> g = GreyAt(image, frame.Point(a, frame.edge_b - kHalfWindowPx + k));
    if (!g) return std::nullopt;
    grey[k] = body_brighter ? *g : -*g;  // rising into the body
  }
  if (grey[kSamples - 1] - grey[0] < min_step_grey) return std::nullopt;
  // Rises of less than a tenth of the step are noise; the centroid of the rest is the edge (between samples k and
  // k + 1 for the rise grey[k + 1] - grey[k]).
  const double floor = 0.1 * (grey[kSamples - 1] - grey[0]) / kSamples;
  double weight = 0.0, moment = 0.0;
  for (int k = 0; k + 1 < kSamples; ++k) {
    const double rise = grey[k + 1] - grey[k] - floor;
    if (rise <= 0.0) continue;
    weight += rise;
    moment += rise * (k + 0.5);
  }
  if (weight <= 0.0) return std::nullopt;
  return frame.edge_b - kHalfWindowPx + moment / weight;
}

struct LineFit {
  double b0 = 0.0;     // b at a = a_mid
  double slope = 0.0;  // db / da
  double a_mid = 0.0;
};

// Least squares b = b0 + slope (a - a_mid) over the points with keep[i].
std::optional<LineFit> FitLine(const std::vector<double>& a, const std::vector<double>& b,
                               const std::vector<char>& keep) {
  double n = 0.0, sa = 0.0, sb = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (keep[i]) n += 1.0, sa += a[i], sb += b[i];
  }
  if (n < kMinStations) return std::nullopt;
  LineFit fit;
  fit.a_mid = sa / n;
  const double b_mean = sb / n;
  double saa = 0.0, sab = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!keep[i]) continue;
    saa += (a[i] - fit.a_mid) * (a[i] - fit.a_mid);
    sab += (a[i] - fit.a_mid) * (b[i] - b_mean);
  }
  if (!(saa > 0.0)) return std::nullopt;
  fit.slope = sab / saa;
  fit.b0 = b_mean;
  return fit;
}

// One refinement over the whole edge in view.
bool RefineOnce(const cv::Mat& image, bool body_brighter, double min_step_grey, RulerInImage* frame) {
  // The range of a over the image.
  double min_a = 1e300, max_a = -1e300;
  for (const Eigen::Vector2d& corner : {Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(image.cols - 1.0, 0.0),
                                        Eigen::Vector2d(0.0, image.rows - 1.0),
                                        Eigen::Vector2d(image.cols - 1.0, image.rows - 1.0)}) {
    min_a = std::min(min_a, frame->A(corner));
    max_a = std::max(max_a, frame->A(corner));
  }
  std::vector<double> as, bs;
  for (double a = min_a; a <= max_a; a += kStationStepPx) {
    if (const std::optional<double> b = StepOnScanline(image, *frame, a, body_brighter, min_step_grey)) {
      as.push_back(a);
      bs.push_back(*b);
    }
  }
  std::vector<char> keep(as.size(), 1);
  std::optional<LineFit> fit = FitLine(as, bs, keep);
  // Outliers (dust, a graduation's end too near, a corner): beyond 3 x the median residual (at least 0.5 px).
  for (int pass = 0; pass < 2 && fit; ++pass) {
    std::vector<double> residuals;
    for (std::size_t i = 0; i < as.size(); ++i) {
      residuals.push_back(std::abs(bs[i] - fit->b0 - fit->slope * (as[i] - fit->a_mid)));
    }
    std::vector<double> sorted = residuals;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2), sorted.end());
    const double limit = std::max(0.5, 3.0 * sorted[sorted.size() / 2]);
    for (std::size_t i = 0; i < as.size(); ++i) keep[i] = residuals[i] <= limit;
    fit = FitLine(as, bs, keep);
  }
  if (!fit) return false;
  // The fitted line in the image: through frame.Point(a_mid, b0), direction along + slope across.
  const Eigen::Vector2d point = frame->Point(fit->a_mid, fit->b0);
  const Eigen::Vector2d along = (frame->along + fit->slope * frame->across).normalized();
  frame->along = along;
  frame->across = Eigen::Vector2d(along.y(), -along.x());  // as along = (-across.y, across.x)
  frame->edge_b = frame->B(point);
  return true;
}

}  // namespace

bool RefineStraightEdge(const cv::Mat& image, bool body_brighter, double min_step_grey, RulerInImage* frame) {
  RulerInImage refined = *frame;
  // Twice over the whole edge in view: the coarse direction is good to about 0.1 degree, 1.5 px at the ends of a
  // 1280 px frame, well inside the scanlines' window; the second pass centres the window on the refined line. (A
  // first pass near the centre alone would rest on the few scanlines that a finger over the centre leaves.)
  for (int pass = 0; pass < 2; ++pass) {
    if (!RefineOnce(image, body_brighter, min_step_grey, &refined)) return false;
  }
  *frame = refined;
  return true;
}

}  // namespace rmc::vision::detail
