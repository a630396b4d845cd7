// Graduations on either side of the tracked pair, for the ruler plane's orientation (ruler_side_graduations.h).
#include "ruler_side_graduations.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

namespace rmc::vision::detail {

namespace {

// How far the predicted line may be from the fitted one: the prediction is good to ~0.1 px (docs/vision.md); more
// is a fit that found another step.
constexpr double kMaxPredictionErrorPx = 1.5;

// Of a side fit's scanlines, the most that may be dropped as outliers.
constexpr double kMaxSideRejectedFraction = 0.05;
// Graduations tried on a side before giving up on it.
constexpr std::size_t kSideTries = 2;

struct Window {
  StepWindow window;
  Eigen::Vector2d middle_ideal_px = Eigen::Vector2d::Zero();
};

// The fit window of the edge x = x_m (ruler, relative to c) of a graduation `length_m` long, kept end_margin_px from
// its ends as the pair's windows are, or nullopt when it is not wholly inside the image.
std::optional<Window> EdgeWindow(const cv::Mat& image, const IdealPixelMap& ideal, const CameraModel& camera,
                                 const RulerSpec& ruler, const MeasurementOptions& options, const PairGeometry& pair,
                                 double dx_m, double length_m, int half_width, const SideFitSettings& settings) {
  const double margin_m = options.end_margin_px * pair.distance_m / camera.fx_px;
  const double y0 = ruler.mark_start_m + margin_m - pair.edge_m;
  const double y1 = ruler.mark_start_m + length_m - margin_m - pair.edge_m;
  const Eigen::Vector2d begin = ProjectFromAxisPoint(camera, pair.orientation, pair.distance_m, dx_m, y0);
  const Eigen::Vector2d end = ProjectFromAxisPoint(camera, pair.orientation, pair.distance_m, dx_m, y1);
  const Eigen::Vector2d raw_begin = ideal.Raw(begin), raw_end = ideal.Raw(end);
  const double room = half_width + 2.0;
  for (const Eigen::Vector2d& p : {raw_begin, raw_end}) {
    if (!(p.x() >= room && p.y() >= room && p.x() <= image.cols - 1 - room && p.y() <= image.rows - 1 - room)) {
      return std::nullopt;
    }
  }
  return Window{{raw_begin, raw_end, half_width, settings.scanline_step, settings.blur_px}, 0.5 * (begin + end)};
}

// How far across itself (along `normal_px`) the window must move onto the step of the expected sign (`facing` = +1:
// dark to bright along `normal_px`) strongest within +-reach px: the pair's tilt about the ruler's y is uncertain by
// ~1e-3 rad times t / c_y (docs/vision.md), which can put a graduation near the image's side a few pixels off its
// prediction. The profile across the window is the mean of samples along it, so noise cannot fake the step.
std::optional<double> StepShift(const cv::Mat& image, const Eigen::Vector2d& normal_px, double facing, double reach_px,
                                const Window& window) {
  constexpr int kAlong = 24;
  constexpr double kStepPx = 0.5;
  const int count = static_cast<int>(2.0 * reach_px / kStepPx) + 1;
  std::vector<double> profile(count, 0.0);
  auto grey = [&](const Eigen::Vector2d& p) {
    const int u = static_cast<int>(std::floor(p.x())), v = static_cast<int>(std::floor(p.y()));
    if (u < 0 || v < 0 || u + 1 >= image.cols || v + 1 >= image.rows) return -1.0;
    const double fu = p.x() - u, fv = p.y() - v;
    return (1 - fv) * ((1 - fu) * image.at<uint8_t>(v, u) + fu * image.at<uint8_t>(v, u + 1)) +
           fv * ((1 - fu) * image.at<uint8_t>(v + 1, u) + fu * image.at<uint8_t>(v + 1, u + 1));
  };
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector2d shift = (-reach_px + i * kStepPx) * normal_px;
    for (int k = 0; k < kAlong; ++k) {
      const double f = (k + 0.5) / kAlong;
      const double g = grey(window.window.begin_px + f * (window.window.end_px - window.window.begin_px) + shift);
      if (g < 0.0) return std::nullopt;  // the search leaves the image
      profile[i] += g / kAlong;
    }
  }
  int best = -1;
  double steepest = 0.0;
  for (int i = 1; i + 1 < count; ++i) {
    const double rise = facing * (profile[i + 1] - profile[i - 1]);
    if (rise > steepest) {
      steepest = rise;
      best = i;
    }
  }
  if (best < 0) return std::nullopt;
  return -reach_px + best * kStepPx;
}

void Shift(const Eigen::Vector2d& by_px, Window* window) {
  window->window.begin_px += by_px;
  window->window.end_px += by_px;
  window->middle_ideal_px += by_px;  // the lens moves a point by the same to < 0.01 px over a few pixels
}

// The graduation edge's fit, when it is the step predicted: the right sign, where predicted, clean.
std::optional<ImageLineIdeal> Accepted(const StepFit& fit, const Window& window, const Eigen::Vector2d& along_ideal,
                                       double expected_facing, const MeasurementOptions& options,
                                       const SideFitSettings& settings) {
  const int scanlines = fit.scanlines_used + fit.scanlines_rejected;
  // Stricter than the pair's fits: a side fit is optional, and one that lost scanlines to something beside the
  // edge (an occluder's border a few pixels off drops some and biases the rest) would tilt the plane.
  const bool clean = fit.ok && fit.clipped_fraction <= options.max_clipped_fraction &&
                     fit.scanlines_rejected <= kMaxSideRejectedFraction * scanlines &&
                     fit.blur_sigma_px <= options.max_blur_sigma_px &&
                     fit.bright_grey - fit.dark_grey >= settings.min_contrast_grey;
  if (!clean) return std::nullopt;
  if (fit.normal.dot(along_ideal) * expected_facing < 0.9) return std::nullopt;
  if (!(std::abs(fit.SignedDistance(window.middle_ideal_px)) < kMaxPredictionErrorPx)) return std::nullopt;
  return ImageLineIdeal{fit.normal, fit.anchor_px};
}

}  // namespace

std::vector<GraduationEdgeLine> FitSideGraduations(const cv::Mat& image, const IdealPixelMap& ideal,
                                               const CameraModel& camera, const RulerSpec& ruler,
                                               const MeasurementOptions& options, const PairGeometry& pair,
                                               const SideFitSettings& settings) {
  std::vector<GraduationEdgeLine> lines;
  const double pitch_px = camera.fx_px * ruler.pitch_m / pair.distance_m;
  const double width_px = ruler.line_width_m * pitch_px / ruler.pitch_m;
  // As the pair's windows (ruler_measurement_lines.cc): wide enough for the blurred step to flatten out, short of
  // the bar's other edge.
  const int half_width = static_cast<int>(
      std::max(3.0, std::min(std::clamp(3.5 * settings.blur_px + 1.5, 4.0, 16.0), 0.45 * width_px)));
  const int reach = static_cast<int>(std::hypot(image.cols, image.rows) / pitch_px) + 1;
  const Eigen::Vector3d x = pair.orientation.R_camera_ruler.col(0);
  const Eigen::Vector2d along_ideal = Eigen::Vector2d(camera.fx_px * x.x(), camera.fy_px * x.y()).normalized();
  const Eigen::Vector2d principal(camera.cx_px, camera.cy_px);
  // The pair is graduations 0 and 1; on each side (j <= -1, j >= 2) the graduation whose fit tells most about the
  // convergence: the information on a line's angle grows with the cube of its length, its lever on the
  // convergence with the square of its distance from the centre (a major graduation halfway out beats a minor one
  // at the image's side).
  for (const int side : {-1, 1}) {
    struct Candidate {
      double score = 0.0;
      int j = 0;
      Window lower, upper;
    };
    std::vector<Candidate> candidates;
    for (int j = side < 0 ? -1 : 2; std::abs(j) <= reach; j += side) {
      if (j < pair.lowest || j > pair.highest) continue;
      const double length_m = GraduationLength(ruler, pair.first_index + j);
      const double centre_dx = j * ruler.pitch_m - pair.along_m;
      const auto lower = EdgeWindow(image, ideal, camera, ruler, options, pair, centre_dx - 0.5 * ruler.line_width_m,
                                    length_m, half_width, settings);
      const auto upper = EdgeWindow(image, ideal, camera, ruler, options, pair, centre_dx + 0.5 * ruler.line_width_m,
                                    length_m, half_width, settings);
      if (!lower || !upper) continue;
      const double lever_px = (lower->middle_ideal_px - principal).dot(along_ideal);
      const double length_px = (lower->window.end_px - lower->window.begin_px).norm();
      candidates.push_back({lever_px * lever_px * length_px * length_px * length_px, j, *lower, *upper});
    }
    std::sort(candidates.begin(), candidates.end(),
              [](const Candidate& a, const Candidate& b) { return a.score > b.score; });
    // The best, or when its fits are refused (out of focus at the image's side, a speck of dust) the next best.
    const std::size_t tries = std::min<std::size_t>(candidates.size(), kSideTries);
    for (std::size_t c = 0; c < tries; ++c) {
      Candidate& candidate = candidates[c];
      // The lower edge steps from body to bar along +x, so its normal (dark to bright) points to -x.
      const double facings[2] = {-1.0, 1.0};
      const Eigen::Vector2d direction_px =
          (candidate.lower.window.end_px - candidate.lower.window.begin_px).normalized();
      const Eigen::Vector2d across_px(-direction_px.y(), direction_px.x());
      // The search must not reach the neighbouring graduations' edges of the same sign, a pitch away.
      const double reach_px = std::min(0.35 * pitch_px, 40.0);
      Window* windows[2] = {&candidate.lower, &candidate.upper};
      const double sign = across_px.dot(along_ideal) >= 0.0 ? 1.0 : -1.0;
      const auto lower_shift = StepShift(image, across_px, facings[0] * sign, reach_px, candidate.lower);
      const auto upper_shift = StepShift(image, across_px, facings[1] * sign, reach_px, candidate.upper);
      // Both edges of a graduation move together; steps that do not are something else (a shadow's or an
      // occluder's border, another graduation).
      if (!lower_shift || !upper_shift || !(std::abs(*lower_shift - *upper_shift) < kMaxPredictionErrorPx)) continue;
      Shift(*lower_shift * across_px, &candidate.lower);
      Shift(*upper_shift * across_px, &candidate.upper);
      const std::size_t before = lines.size();
      for (int e = 0; e < (settings.lower_edge_only ? 1 : 2); ++e) {
        const StepFit fit = FitBlurredStep(image, ideal, windows[e]->window);
        if (auto line = Accepted(fit, *windows[e], along_ideal, facings[e], options, settings)) {
          lines.push_back(
              {*line, candidate.j * ruler.pitch_m + 0.5 * facings[e] * ruler.line_width_m, fit.covariance(1, 1)});
        }
      }
      if (lines.size() > before) break;
    }
  }
  return lines;
}

}  // namespace rmc::vision::detail
