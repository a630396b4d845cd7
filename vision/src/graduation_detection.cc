#include "graduation_detection.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "edge_line_refinement.h"
#include "ruler_measurement_text.h"
#include "ruler_projection.h"

namespace rmc::vision::detail {

namespace {

struct Dip {
  double bin = 0.0;       // centre, sub-bin
  double width_bins = 0.0;
  double depth = 0.0;
};

// Runs of the profile below baseline - fraction x (baseline - floor); the baseline is the 80th percentile (the
// ruler body between graduations).
std::vector<Dip> FindDips(const std::vector<double>& profile, double fraction, double min_depth) {
  std::vector<double> valid;
  for (double value : profile) {
    if (std::isfinite(value)) valid.push_back(value);
  }
  std::vector<Dip> dips;
  if (valid.size() < 8) return dips;
  std::sort(valid.begin(), valid.end());
  const double baseline = valid[valid.size() * 8 / 10];
  const double floor = valid.front();
  if (baseline - floor < min_depth) return dips;
  const double threshold = baseline - fraction * (baseline - floor);
  std::size_t i = 0;
  while (i < profile.size()) {
    if (!(profile[i] < threshold)) {
      ++i;
      continue;
    }
    std::size_t end = i;
    double lowest = profile[i];
    while (end < profile.size() && profile[end] < threshold) {
      lowest = std::min(lowest, profile[end]);
      ++end;
    }
    // A run touching an invalid bin or the profile's end may be cut: skip it.
    const bool cut = i == 0 || end >= profile.size() || !std::isfinite(profile[i - 1]) || !std::isfinite(profile[end]);
    if (!cut) {
      // Centroid of the missing light, and the width at half the dip's own depth.
      const double half = baseline - 0.5 * (baseline - lowest);
      double weight = 0.0, moment = 0.0, width = 0.0;
      for (std::size_t k = i - 1; k <= end; ++k) {
        const double missing = std::max(0.0, baseline - profile[k]);
        weight += missing;
        moment += missing * static_cast<double>(k);
        if (profile[k] < half) width += 1.0;
      }
      if (weight > 0.0) dips.push_back({moment / weight, width, baseline - lowest});
    }
    i = end;
  }
  return dips;
}

// Fewest pixels (of the halved image) a projection bin must hold to be a mean.
constexpr double kMinBinWeight = 4.0;

// Calls visit(c2, s2, m2) for every pixel whose gradient magnitude m reaches min_magnitude, with c2 = m^2 cos(2 phi)
// and s2 = m^2 sin(2 phi) of its direction phi (from x^2 - y^2 and 2 x y: no angle is computed per pixel).
// gx, gy: Scharr derivatives of the halved image (Scharr, not Sobel: on steps as sharp as the halved image's, the
// 3 x 3 Sobel turns the gradient by up to 0.85 degree near 22.5 degrees; Scharr's kernel is isotropic to about 0.1).
template <typename Visit>
void ForEachStrongGradient(const cv::Mat& gx, const cv::Mat& gy, double min_magnitude, Visit visit) {
  const float min_square = static_cast<float>(min_magnitude * min_magnitude);
  for (int v = 0; v < gx.rows; ++v) {
    const float* x = gx.ptr<float>(v);
    const float* y = gy.ptr<float>(v);
    for (int u = 0; u < gx.cols; ++u) {
      const float xx = x[u] * x[u], yy = y[u] * y[u];
      const float square = xx + yy;
      if (square < min_square) continue;
      visit(static_cast<double>(xx - yy), 2.0 * x[u] * y[u], static_cast<double>(square));
    }
  }
}

// The orientation of the ruler's axes modulo 90 degrees: gradients of the graduations' edges and of the straight
// edge all point along the two axes, so 4 x their angle agrees; weighted by the squared magnitude.
double AxisAngle(const cv::Mat& gx, const cv::Mat& gy, double min_magnitude) {
  double c4 = 0.0, s4 = 0.0;
  ForEachStrongGradient(gx, gy, min_magnitude, [&](double c2, double s2, double square) {
    // m^2 cos(4 phi) and m^2 sin(4 phi) from cos(2 phi) = c2 / m^2, sin(2 phi) = s2 / m^2.
    c4 += (c2 * c2 - s2 * s2) / square;
    s4 += 2.0 * c2 * s2 / square;
  });
  return 0.25 * std::atan2(s4, c4);
}

// The mean direction of one family of edges: the gradients within 20 degrees of `angle` (modulo 180), by the doubled
// angle weighted by the squared magnitude. The two families (the graduations' sides, the straight edge) are
// perpendicular on the ruler but not in the image of a tilted camera (perspective), where the edge can lean by
// several degrees from the graduations' normal; AxisAngle's mean of both is then off for each.
double FamilyAngle(const cv::Mat& gx, const cv::Mat& gy, double angle, double min_magnitude) {
  const double cos_limit = std::cos(2.0 * 20.0 * 3.14159265358979323846 / 180.0);
  const double c0 = std::cos(2.0 * angle), s0 = std::sin(2.0 * angle);
  double c2_sum = 0.0, s2_sum = 0.0;
  ForEachStrongGradient(gx, gy, min_magnitude, [&](double c2, double s2, double square) {
    if ((c2 * c0 + s2 * s0) < cos_limit * square) return;
    c2_sum += c2;
    s2_sum += s2;
  });
  return c2_sum == 0.0 && s2_sum == 0.0 ? angle : 0.5 * std::atan2(s2_sum, c2_sum);
}

// Largest step of a profile: mean of `w` bins after minus `w` bins before; its bin boundary and signed height.
struct Step {
  double bin = 0.0;
  double height = 0.0;
  double bright = 0.0;  // mean levels either side
  double dark = 0.0;
};
Step LargestStep(const std::vector<double>& profile, int w) {
  Step best;
  for (std::size_t i = static_cast<std::size_t>(w); i + static_cast<std::size_t>(w) <= profile.size(); ++i) {
    double before = 0.0, after = 0.0;
    for (int k = 0; k < w; ++k) {
      before += profile[i - 1 - static_cast<std::size_t>(k)];
      after += profile[i + static_cast<std::size_t>(k)];
    }
    const double height = (after - before) / w;
    // NaN bins (too few pixels) make the sums NaN, and the comparison false.
    if (std::abs(height) > std::abs(best.height)) {
      best = {static_cast<double>(i), height, std::max(before, after) / w, std::min(before, after) / w};
    }
  }
  return best;
}

// The distinct lengths of the ruler's graduations, shortest first.
std::vector<double> DistinctLengths(const RulerSpec& ruler) {
  std::vector<double> lengths{ruler.minor_length_m};
  if (ruler.mid_every > 0) lengths.push_back(ruler.mid_length_m);
  if (ruler.major_every > 0) lengths.push_back(ruler.major_length_m);
  std::sort(lengths.begin(), lengths.end());
  lengths.erase(std::unique(lengths.begin(), lengths.end()), lengths.end());
  return lengths;
}

// Mean grey level of a small patch centred at (a, b) of the ruler frame: +-half_a by +-half_b pixels; nullopt when
// it leaves the image.
std::optional<double> PatchMean(const cv::Mat& image, const RulerInImage& frame, double a, double b, double half_a,
                                double half_b) {
  double sum = 0.0;
  int count = 0;
  for (int i = -2; i <= 2; ++i) {
    for (int j = -2; j <= 2; ++j) {
      const Eigen::Vector2d p = frame.Point(a + half_a * i / 2.0, b + half_b * j / 2.0);
      const long u = std::lround(p.x()), v = std::lround(p.y());
      if (u < 0 || v < 0 || u >= image.cols || v >= image.rows) return std::nullopt;
      sum += image.at<unsigned char>(static_cast<int>(v), static_cast<int>(u));
      ++count;
    }
  }
  return sum / count;
}

}  // namespace

std::optional<double> ProbeGraduationLength(const cv::Mat& image, const RulerSpec& ruler, const RulerInImage& frame,
                                            double a, double min_contrast_grey) {
  const std::vector<double> lengths = DistinctLengths(ruler);
  if (lengths.size() == 1) return lengths.front();
  const double scale = frame.px_per_m;
  const double start_b = frame.edge_b + ruler.mark_start_m * scale;
  const double half_a = std::max(1.0, 0.25 * ruler.line_width_m * scale);
  const double half_b = 2.0;
  // References in the part every graduation has: the bar itself, and the body half a pitch beside it.
  const double reference_b = start_b + 0.5 * lengths.front() * scale;
  const std::optional<double> dark = PatchMean(image, frame, a, reference_b, half_a, half_b);
  const std::optional<double> bright = PatchMean(image, frame, a + 0.5 * frame.pitch_px, reference_b, half_a, half_b);
  if (!dark || !bright || *bright - *dark < min_contrast_grey) return std::nullopt;
  const double threshold = 0.5 * (*dark + *bright);
  // Probes half-way between consecutive lengths: dark means the graduation is longer than that.
  std::size_t longer_than = 0;
  bool ended = false;
  for (std::size_t i = 0; i + 1 < lengths.size(); ++i) {
    const double b = start_b + 0.5 * (lengths[i] + lengths[i + 1]) * scale;
    const std::optional<double> probe = PatchMean(image, frame, a, b, half_a, half_b);
    if (!probe) {
      if (ended) break;  // already decided by an earlier bright probe
      return std::nullopt;
    }
    const bool is_dark = *probe < threshold;
    if (is_dark && ended) return std::nullopt;  // dark beyond a gap: not a plain graduation
    if (is_dark) longer_than = i + 1;
    if (!is_dark) ended = true;
  }
  return lengths[longer_than];
}

RulerDetection DetectRuler(const cv::Mat& image, const RulerSpec& ruler, const Eigen::Vector2d& principal_point_px,
                           const DetectionSettings& settings) {
  RulerDetection out;
  // Exposure first: nothing to see, or a body burnt out to white.
  {
    int histogram[256] = {0};
    for (int v = 0; v < image.rows; v += 2) {
      const unsigned char* row = image.ptr<unsigned char>(v);
      for (int u = 0; u < image.cols; u += 2) ++histogram[row[u]];
    }
    const int total = ((image.rows + 1) / 2) * ((image.cols + 1) / 2);
    int low = 0, high = 255, seen = 0;
    while (low < 255 && (seen += histogram[low]) < total / 200) ++low;
    seen = 0;
    while (high > 0 && (seen += histogram[high]) < total / 200) --high;
    if (high - low < settings.min_contrast_grey) {
      out.status = MeasurementStatus::kBlank;
      out.reason = "no contrast: 99 % of the pixels are within grey " + std::to_string(low) + ".." +
                   std::to_string(high);
      return out;
    }
    const double white = static_cast<double>(histogram[255]) / total;
    if (white > settings.max_clipped_image_fraction) {
      out.status = MeasurementStatus::kSaturated;
      out.reason = Fixed(100.0 * white, 1) + " % of the image is clipped at 255 (over-exposed)";
      return out;
    }
  }

  cv::Mat small;
  cv::resize(image, small, cv::Size(image.cols / 2, image.rows / 2), 0.0, 0.0, cv::INTER_AREA);
  // Gradients under half of what the weakest step of interest gives (a step of min_contrast is about 8 x min_contrast
  // in the Scharr derivative of the halved, and thereby blurred, image: its weights are 3, 10, 3 over two pixels)
  // are noise or shading.
  cv::Mat gx, gy;
  cv::Scharr(small, gx, CV_32F, 1, 0);
  cv::Scharr(small, gy, CV_32F, 0, 1);
  const double angle = AxisAngle(gx, gy, 4.0 * settings.min_contrast_grey);
  // Each family's own direction (FamilyAngle): the straight edge's step is then sharp in its projection however the
  // perspective leans it against the graduations.
  const double angle1 = FamilyAngle(gx, gy, angle, 4.0 * settings.min_contrast_grey);
  const double angle2 = FamilyAngle(gx, gy, angle + 0.5 * 3.14159265358979323846, 4.0 * settings.min_contrast_grey);
  const Eigen::Vector2d e1(std::cos(angle1), std::sin(angle1));
  const Eigen::Vector2d e2(std::cos(angle2), std::sin(angle2));

  // Projections of the halved image onto both axes.
  const Eigen::Vector2d corners[4] = {{0.0, 0.0}, {small.cols - 1.0, 0.0}, {0.0, small.rows - 1.0},
                                      {small.cols - 1.0, small.rows - 1.0}};
  double min1 = 1e300, max1 = -1e300, min2 = 1e300, max2 = -1e300;
  for (const Eigen::Vector2d& c : corners) {
    min1 = std::min(min1, e1.dot(c)), max1 = std::max(max1, e1.dot(c));
    min2 = std::min(min2, e2.dot(c)), max2 = std::max(max2, e2.dot(c));
  }
  Projection profile1(min1, max1), profile2(min2, max2);
  for (int v = 0; v < small.rows; ++v) {
    const unsigned char* row = small.ptr<unsigned char>(v);
    for (int u = 0; u < small.cols; ++u) {
      profile1.Add(e1.x() * u + e1.y() * v, row[u]);
      profile2.Add(e2.x() * u + e2.y() * v, row[u]);
    }
  }
  // A bin needs a few pixels' worth of weight to be a mean at all; a tenth of the fullest bin keeps the bins near a
  // corner of a turned image, where the straight edge may well be (a third, as before, lost it at 45 degrees).
  const std::vector<double> means1 = profile1.Means(std::max(kMinBinWeight, 0.1 * profile1.MaxWeight()));
  const std::vector<double> means2 = profile2.Means(std::max(kMinBinWeight, 0.1 * profile2.MaxWeight()));
  constexpr int kStepBins = 6;  // 12 px either side: the table, and the gap before the graduations
  const Step step1 = LargestStep(means1, kStepBins);
  const Step step2 = LargestStep(means2, kStepBins);
  const bool edge_on_1 = std::abs(step1.height) >= std::abs(step2.height);
  const Step& edge_step = edge_on_1 ? step1 : step2;
  // The straight edge steps from the body's reflectance to the table's: at least half of what the brighter side's
  // level and the ruler's reflectances predict (the ends of the graduations step by far less).
  const double brighter = std::max(edge_step.bright, edge_step.dark);
  const double reflectance_ratio = std::min(ruler.reflectance_body, ruler.reflectance_beyond_edge) /
                                   std::max(ruler.reflectance_body, ruler.reflectance_beyond_edge);
  const double predicted = brighter * (1.0 - reflectance_ratio);
  if (std::abs(edge_step.height) < std::max(0.5 * settings.min_contrast_grey, 0.5 * predicted)) {
    out.status = MeasurementStatus::kEdgeNotFound;
    out.reason = "no straight edge in view: the largest step across the image is " +
                 Fixed(std::abs(edge_step.height), 1) + " grey levels, the ruler's edge should step by about " +
                 Fixed(predicted, 0);
    return out;
  }
  // The across axis points from the edge into the body: towards the brighter side when the body is the brighter.
  const Eigen::Vector2d edge_axis = edge_on_1 ? e1 : e2;
  const bool body_brighter = ruler.reflectance_body >= ruler.reflectance_beyond_edge;
  const double sign = (edge_step.height > 0.0) == body_brighter ? 1.0 : -1.0;
  RulerInImage& frame = out.frame;
  frame.across = sign * edge_axis;
  frame.along = Eigen::Vector2d(-frame.across.y(), frame.across.x());
  // Halved pixel (x, y) covers full pixels 2x, 2x + 1: full = 2 small + 0.5.
  const double edge_s = (edge_on_1 ? profile1 : profile2).origin() + edge_step.bin;
  frame.edge_b = 2.0 * sign * edge_s + 0.5 * (frame.across.x() + frame.across.y());
  // The direction and the edge to a fraction of a pixel, from the edge's own scanlines in the full image (kept
  // coarse when too little of the edge is in view for that).
  RefineStraightEdge(image, body_brighter, std::max(settings.min_contrast_grey, 0.5 * predicted), &frame);
  const double half_pixel = 0.5 * (frame.across.x() + frame.across.y());
  const double along_half_pixel = 0.5 * (frame.along.x() + frame.along.y());
  const double edge_small_b = 0.5 * (frame.edge_b - half_pixel);  // in the halved image

  // Projection along the ruler of a band of the body, [b0, b1) halved pixels from the edge.
  auto along_profile = [&](double b0, double b1, double* origin) {
    const Eigen::Vector2d along = frame.along, across = frame.across;
    double min_a = 1e300, max_a = -1e300;
    for (const Eigen::Vector2d& c : corners) {
      min_a = std::min(min_a, along.dot(c));
      max_a = std::max(max_a, along.dot(c));
    }
    Projection profile(min_a, max_a);
    for (int v = 0; v < small.rows; ++v) {
      const unsigned char* row = small.ptr<unsigned char>(v);
      for (int u = 0; u < small.cols; ++u) {
        const double b = across.x() * u + across.y() * v - edge_small_b;
        if (b >= b0 && b < b1) profile.Add(along.x() * u + along.y() * v, row[u]);
      }
    }
    *origin = profile.origin();
    // Bins with a quarter of the fullest one's weight: near the image's corners a bin sees only part of the band.
    return profile.Means(std::max(kMinBinWeight, 0.25 * profile.MaxWeight()));
  };

  // Pass 1, the whole body side clear of the edge's blur: the pitch in pixels, the period of the projection
  // (ProfilePeriod: every graduation contributes; a dip split in two or missed does not matter, as it did when the
  // pitch was the shortest spacing between dips, which one split dip divided by 15 in the lab simulator's frames).
  double origin = 0.0;
  const std::optional<double> expected_bins =
      settings.expected_pitch_px ? std::optional<double>(0.5 * *settings.expected_pitch_px) : std::nullopt;
  const std::optional<double> period = ProfilePeriod(along_profile(3.0, 1e9, &origin), 0.2, expected_bins);
  if (!period) {
    out.status = MeasurementStatus::kTooFewGraduations;
    out.reason = expected_bins ? "no graduations repeat along the edge at the pitch the distance predicts (" +
                                     Fixed(*settings.expected_pitch_px, 1) + " px)"
                               : "no graduations repeat along the edge";
    return out;
  }
  frame.pitch_px = 2.0 * *period;
  frame.px_per_m = frame.pitch_px / ruler.pitch_m;

  // Pass 2, the band every graduation darkens: positions and widths.
  const double band0 = 0.5 * (ruler.mark_start_m + 0.15 * ruler.minor_length_m) * frame.px_per_m;
  const double band1 = 0.5 * (ruler.mark_start_m + 0.85 * ruler.minor_length_m) * frame.px_per_m;
  const std::vector<Dip> dips = FindDips(along_profile(band0, band1, &origin), 0.5, 0.5 * settings.min_contrast_grey);
  const double width_px = ruler.line_width_m * frame.px_per_m;
  int blurred = 0;
  std::vector<DetectedGraduation> found;
  for (const Dip& dip : dips) {
    const double width = 2.0 * dip.width_bins;
    if (width > 1.8 * width_px + 4.0) {
      ++blurred;
      continue;
    }
    if (width < 0.4 * width_px - 2.0) continue;
    found.push_back({2.0 * (origin + dip.bin + 0.5) + along_half_pixel, width, 0});
  }
  if (found.size() < static_cast<std::size_t>(settings.min_graduations)) {
    if (blurred > static_cast<int>(found.size())) {
      out.status = MeasurementStatus::kBlurred;
      out.reason = std::to_string(blurred) + " graduations look wider than " + Fixed(1.8 * width_px + 4.0, 0) +
                   " px (nominal " + Fixed(width_px, 1) + " px): out of focus";
    } else {
      out.status = MeasurementStatus::kTooFewGraduations;
      out.reason = "found " + std::to_string(found.size()) + " graduations, fewer than " +
                   std::to_string(settings.min_graduations);
    }
    return out;
  }
  // On the pitch grid, counted from the graduation nearest the principal point; off-grid dips are something else.
  const double centre_a = frame.A(principal_point_px);
  const auto nearest = std::min_element(found.begin(), found.end(), [&](const auto& x, const auto& y) {
    return std::abs(x.a - centre_a) < std::abs(y.a - centre_a);
  });
  const double reference_a = nearest->a;
  std::vector<DetectedGraduation> on_grid;
  for (DetectedGraduation g : found) {
    const double position = (g.a - reference_a) / frame.pitch_px;
    g.relative = static_cast<int>(std::lround(position));
    if (std::abs(position - g.relative) > 0.2) continue;
    if (!on_grid.empty() && on_grid.back().relative == g.relative) continue;
    on_grid.push_back(g);
  }
  if (on_grid.size() < static_cast<std::size_t>(settings.min_graduations)) {
    out.status = MeasurementStatus::kTooFewGraduations;
    out.reason = "found " + std::to_string(on_grid.size()) + " graduations on a pitch of " +
                 Fixed(frame.pitch_px, 1) + " px, fewer than " + std::to_string(settings.min_graduations);
    return out;
  }
  // The pitch from all of them (least squares of a against the relative index).
  if (on_grid.size() >= 2 && on_grid.back().relative != on_grid.front().relative) {
    double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (const DetectedGraduation& g : on_grid) {
      n += 1, sx += g.relative, sy += g.a, sxx += 1.0 * g.relative * g.relative, sxy += g.relative * g.a;
    }
    frame.pitch_px = (n * sxy - sx * sy) / (n * sxx - sx * sx);
    frame.px_per_m = frame.pitch_px / ruler.pitch_m;
  }
  out.graduations = std::move(on_grid);
  out.status = MeasurementStatus::kOk;
  return out;
}

}  // namespace rmc::vision::detail
