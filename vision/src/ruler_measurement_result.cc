// From the fitted lines of a frame to the ruler measurement's result (ruler_measurement.h): the offsets, the scale,
// the graduation index, the quality, and the state for the next frame.
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "graduation_index.h"
#include "ruler_measurement_fits.h"
#include "ruler_measurement_text.h"
#include "ruler_plane_pose.h"
#include "ruler_side_graduations.h"

namespace rmc::vision::detail {

namespace {

// A tracked pair is kept while c is within this many pitches beyond either of its graduations (MeasureTrackedLines).
constexpr double kPairReachPitches = 0.25;
// How far a ViSP line may be from its fitted edge before it starts again there.
constexpr double kMaxDriftPx = 2.0;
// The along-ruler sigma of a clean frame (noise 2, contrast 150, blur 1 px): quality score 1 (ruler_measurement.h).
constexpr double kCleanSigmaPx = 0.005;

// Signed distance of p from a graduation's centre line along the ruler's +x (ideal px), and its variance.
double CentreDistance(const std::array<StepFit, 2>& edges, const Eigen::Vector2d& p) {
  return 0.5 * (edges[1].SignedDistance(p) - edges[0].SignedDistance(p));
}
double CentreDistanceVariance(const std::array<StepFit, 2>& edges, const Eigen::Vector2d& p) {
  return 0.25 * (edges[0].SignedDistanceVariance(p) + edges[1].SignedDistanceVariance(p));
}

ImageLineIdeal LineOf(const StepFit& fit) { return {fit.normal, fit.anchor_px}; }

// The ruler plane's x comes from the graduations' vanishing point along the edge when they span this many pitches
// (the side graduations of a full image: some 12); the pair alone spans 1.15 (ruler_plane_pose.h).
constexpr double kMinVanishingSpanPitches = 4.0;

// A carried plane (MeasurementPrior::same_orientation) is used while the tracked pair's own plane agrees with it
// within this many standard deviations of their difference.
constexpr double kMaxCarriedDeviationSigmas = 5.0;
// The optical axis' noise in ruler coordinates of one side-fitted frame, either component (docs/vision.md, "Tilted
// camera": 2e-4 rad about the ruler's x; less about its y).
constexpr double kSideFittedAxisSigmaRad = 2e-4;
// The pair's tilt about the ruler's y is uncertain by about this times t / c_y (ruler_side_graduations.h); measured
// on lines tilted 10 degrees about the ruler's y at c_y = 2.3 mm: 1.4e-2 rad RMS, where its angles alone say 7e-4.
constexpr double kPairTiltAboutYRad = 1e-3;

// Whether the tracked pair's plane (`pair_axis`, the optical axis in ruler coordinates from the pair and the edge
// alone) agrees with the carried one, and by how many sigmas it differs (the larger of the two tilts). The pair's
// noise from its fits: the tilt about the ruler's x shows as the convergence of the pair, the difference of the two
// graduations' angles (each the mean of its two edges) over their pitch times the focal length; the tilt about the
// ruler's y as the angle between the straight edge and the graduations over the edge's distance from c.
struct CarriedCheck {
  bool agrees = false;
  double sigmas = 0.0;
};
CarriedCheck CheckCarried(const CameraModel& camera, const FrameFits& fits, double pitch_px, double edge_px,
                          double distance_over_edge, const Eigen::Vector3d& pair_axis,
                          const CarriedPlane& carried) {
  double graduation_angles = 0.0;  // the sum of the four edges' angle variances
  for (const std::array<StepFit, 2>& edges : fits.graduations) {
    for (const StepFit& fit : edges) graduation_angles += fit.covariance(1, 1);
  }
  const double focal_px = 0.5 * (camera.fx_px + camera.fy_px);
  const double pair_about_x = focal_px / pitch_px * 0.5 * std::sqrt(graduation_angles);
  const double pair_about_y = std::max(focal_px / (std::abs(edge_px) + 1.0) *
                                           std::sqrt(fits.edge.covariance(1, 1) + graduation_angles / 16.0),
                                       kPairTiltAboutYRad * distance_over_edge);
  const Eigen::Array3d carried2 = carried.variance();
  // The axis' y moves with the tilt about the ruler's x, its x with the tilt about the ruler's y.
  const Eigen::Vector3d difference = pair_axis - carried.axis();
  CarriedCheck check;
  check.sigmas = std::max(std::abs(difference.y()) / std::sqrt(pair_about_x * pair_about_x + carried2.y()),
                          std::abs(difference.x()) / std::sqrt(pair_about_y * pair_about_y + carried2.x()));
  check.agrees = check.sigmas <= kMaxCarriedDeviationSigmas;
  return check;
}

// The four edges of the tracked pair, x from the centre line of the pair's first graduation.
std::vector<GraduationEdgeLine> PairEdges(const RulerSpec& ruler, const FrameFits& fits) {
  std::vector<GraduationEdgeLine> lines;
  for (std::size_t i = 0; i < 2; ++i) {
    for (std::size_t side = 0; side < 2; ++side) {
      const double x = static_cast<double>(i) * ruler.pitch_m + (side == 0 ? -0.5 : 0.5) * ruler.line_width_m;
      const StepFit& fit = fits.graduations[i][side];
      lines.push_back({LineOf(fit), x, fit.covariance(1, 1)});
    }
  }
  return lines;
}

// What the fitted lines say in the ruler plane (ruler_plane_pose.h): c's offsets from the centre lines of both
// graduations of the pair (each the mean of its two edges' distances, exact under perspective, unlike the image's
// mid-line) and from the straight edge, the pitch between the pair, and the distance t.
struct PlaneReading {
  RulerOrientation orientation;
  double distance_m = 0.0;
  bool distance_from_pitch = false;
  std::array<double, 2> along_m{};  // c_x - x of pair[i]'s centre line
  double edge_m = 0.0;
  double pitch_m = 0.0;             // the pair's spacing, as measured at distance_m
};
PlaneReading ReadInPlane(const CameraModel& camera, const RulerSpec& ruler, const FrameFits& fits,
                         const RulerOrientation& orientation, std::optional<double> distance_m) {
  PlaneReading reading;
  reading.orientation = orientation;
  // Every distance is proportional to t: at t = 1 first, then scaled by the sensor's t or by the ruler's pitch.
  for (std::size_t i = 0; i < 2; ++i) {
    const std::array<StepFit, 2>& edges = fits.graduations[i];
    reading.along_m[i] = 0.5 * (InPlaneDistance(camera, orientation, 1.0, LineOf(edges[1])) -
                                InPlaneDistance(camera, orientation, 1.0, LineOf(edges[0])));
  }
  const bool body_brighter = ruler.reflectance_body >= ruler.reflectance_beyond_edge;
  reading.edge_m = (body_brighter ? 1.0 : -1.0) * InPlaneDistance(camera, orientation, 1.0, LineOf(fits.edge));
  const double pitch_at_unit = reading.along_m[0] - reading.along_m[1];
  reading.distance_from_pitch = !distance_m.has_value();
  reading.distance_m = distance_m ? *distance_m : ruler.pitch_m / pitch_at_unit;
  for (double& along : reading.along_m) along *= reading.distance_m;
  reading.edge_m *= reading.distance_m;
  reading.pitch_m = pitch_at_unit * reading.distance_m;
  return reading;
}

// Finite, and the pair a positive pitch apart in the plane: what any frame the fits accepted gives; anything else is
// refused rather than reported as a number.
bool Usable(const PlaneReading& reading) {
  return std::isfinite(reading.along_m[0]) && std::isfinite(reading.along_m[1]) && std::isfinite(reading.edge_m) &&
         std::isfinite(reading.distance_m) && reading.distance_m > 0.0 && reading.pitch_m > 0.0;
}

// Which of the pair is nearer c in the plane (0 or 1).
std::size_t NearerOfPair(const PlaneReading& reading) {
  return std::abs(reading.along_m[0]) <= std::abs(reading.along_m[1]) ? 0 : 1;
}

// Ideal pixels per metre across the ruler (along its y) at c.
double AcrossScale(const CameraModel& camera, const PlaneReading& reading) {
  constexpr double kStepM = 1e-4;
  const Eigen::Vector2d from = ProjectFromAxisPoint(camera, reading.orientation, reading.distance_m, 0.0, 0.0);
  const Eigen::Vector2d to = ProjectFromAxisPoint(camera, reading.orientation, reading.distance_m, 0.0, kStepM);
  return (to - from).norm() / kStepM;
}

MeasuredLine Drawn(const StepFit& fit, const IdealPixelMap& ideal, MeasuredLine::Role role, int graduation,
                   const MovingEdgeLine* sites) {
  MeasuredLine line;
  line.role = role;
  line.graduation = graduation;
  line.begin_px = ideal.Raw(fit.begin_px);
  line.end_px = ideal.Raw(fit.end_px);
  if (sites != nullptr) line.sites_px = sites->sites();
  line.residual_rms_grey = fit.residual_rms_grey;
  line.blur_sigma_px = fit.blur_sigma_px;
  line.scanlines_used = fit.scanlines_used;
  line.scanlines_rejected = fit.scanlines_rejected;
  return line;
}

int Modulo(int value, int period) { return ((value % period) + period) % period; }

// The graduations in view, numbered from the nearest, and the lengths the image shows of those it can.
struct GraduationsInView {
  std::vector<std::pair<int, Eigen::Vector2d>> centres;  // relative number, a point of the centre line
  std::vector<LengthObservation> lengths;
};
// Where graduation j (from the nearest) is: the ruler's frame in the image along it (raw pixels; its b runs along
// the graduation from the straight edge at the image's scale there) and the a of its centre line.
struct FrameAlong {
  RulerInImage frame;
  double a = 0.0;
};
GraduationsInView ReadLengths(const cv::Mat& image, const RulerSpec& ruler, double pitch_px,
                              const std::function<FrameAlong(int)>& graduation, double min_contrast_grey) {
  GraduationsInView out;
  const int reach = static_cast<int>(std::hypot(image.cols, image.rows) / pitch_px) + 1;
  for (int j = -reach; j <= reach; ++j) {
    const FrameAlong at = graduation(j);
    const double b = at.frame.edge_b + (ruler.mark_start_m + 0.5 * ruler.minor_length_m) * at.frame.px_per_m;
    const Eigen::Vector2d point = at.frame.Point(at.a, b);
    // (NaN fails every comparison: a graduation the plane cannot put on the image is left out explicitly.)
    if (!(point.x() >= 0 && point.y() >= 0 && point.x() <= image.cols - 1 && point.y() <= image.rows - 1)) continue;
    out.centres.emplace_back(j, point);
    if (const auto length = ProbeGraduationLength(image, ruler, at.frame, at.a, min_contrast_grey)) {
      out.lengths.push_back({j, *length});
    }
  }
  return out;
}

// Graduation j of a tilted view, `x_m` from c along the ruler: its image is not a pitch times j from the nearest
// (the pitch changes across the image by some tan(tilt) x 12 % at 1280 px), nor perpendicular to the edge, nor at
// the pitch's scale across; the ruler plane says where it is.
FrameAlong FrameAlongGraduation(const CameraModel& camera, const IdealPixelMap& ideal, const RulerSpec& ruler,
                                const PlaneReading& reading, double x_m) {
  constexpr double kAcrossM = 1e-3;
  auto raw = [&](double dx, double dy) {
    return ideal.Raw(ProjectFromAxisPoint(camera, reading.orientation, reading.distance_m, dx, dy));
  };
  const Eigen::Vector2d on_edge = raw(x_m, -reading.edge_m);
  const Eigen::Vector2d up = raw(x_m, kAcrossM - reading.edge_m);
  const Eigen::Vector2d next = raw(x_m + ruler.pitch_m, -reading.edge_m);
  FrameAlong at;
  at.frame.across = (up - on_edge).normalized();
  at.frame.along = Eigen::Vector2d(-at.frame.across.y(), at.frame.across.x());
  at.frame.edge_b = at.frame.B(on_edge);
  at.frame.px_per_m = (up - on_edge).norm() / kAcrossM;
  at.frame.pitch_px = at.frame.along.dot(next - on_edge);
  at.a = at.frame.A(on_edge);
  return at;
}

// The carried plane's check (MeasurementPrior::same_orientation): the optical axis from the pair and one edge of a
// side graduation on either side, every fourth scanline, differs from the carried one's by 6.2e-4 rad RMS in its y
// (the tilt about the ruler's x) and 2.2e-4 rad in its x (about the ruler's y), the carried plane's own noise
// included (33 frames of tests/test_vision_tilt.cc, 10 degrees about x and 4 / -10 degrees about x / y).
constexpr double kCheckAboutXSigmaRad = 6e-4;
constexpr double kCheckAboutYSigmaRad = 2.5e-4;

// Whether the check's axis (ruler coordinates) agrees with the carried one: within 5 sigma of their difference,
// at most 3.2 mrad about the ruler's x and 1.6 mrad about its y (docs/vision.md, "Tilted camera").
bool Confirms(const Eigen::Vector3d& check_axis, const CarriedPlane& carried) {
  const Eigen::Vector3d difference = check_axis - carried.axis();
  const Eigen::Array3d carried2 = carried.variance();
  auto within = [&](double deviation, double sigma, double carried_variance) {
    return std::abs(deviation) <= kMaxCarriedDeviationSigmas * std::sqrt(sigma * sigma + carried_variance);
  };
  return within(difference.y(), kCheckAboutXSigmaRad, carried2.y()) &&
         within(difference.x(), kCheckAboutYSigmaRad, carried2.x());
}

// The plane from the pair and side graduations fitted where `reading`'s plane puts them (ruler_side_graduations.h),
// and how many graduation edges gave it; nullopt when no side edge could be fitted or the lines make no plane.
// `check_only`: one edge a side, every fourth scanline (the check of a carried plane).
struct SidePlane {
  PlaneReading reading;
  int lines = 0;
};
std::optional<SidePlane> FitSidePlane(const MeasurerState& state, const cv::Mat& image, const FrameFits& fits,
                                      const PlaneReading& reading, int first_index, int period,
                                      std::optional<double> distance_m, bool check_only) {
  const RulerSpec& ruler = state.ruler;
  PairGeometry pair{reading.orientation, reading.distance_m, reading.along_m[0], reading.edge_m};
  pair.first_index = first_index;
  if (period == 0) {  // the ruler's ends are known only for an absolute index
    pair.lowest = ruler.first_graduation - pair.first_index;
    pair.highest = ruler.last_graduation - pair.first_index;
  }
  double weakest = std::numeric_limits<double>::infinity();
  for (const std::array<StepFit, 2>& edges : fits.graduations) {
    for (const StepFit& fit : edges) weakest = std::min(weakest, fit.bright_grey - fit.dark_grey);
  }
  // A side edge with much less contrast than the pair's is partly something else (as for the pair).
  SideFitSettings settings{fits.edge.blur_sigma_px, 0.6 * weakest, check_only, check_only ? 4 : 1};
  std::vector<GraduationEdgeLine> lines =
      FitSideGraduations(image, state.ideal, state.camera, ruler, state.options, pair, settings);
  // Side graduations on both sides of the pair, or none: lines on one side only (the ruler's end in view) span too
  // little of the image to tell the convergence, and their plane can be off by tens of degrees (a frame at
  // graduation 0 read a 42 deg tilt); the pair's own plane is then the better one.
  const bool before = std::any_of(lines.begin(), lines.end(), [](const GraduationEdgeLine& l) { return l.x_m < 0.0; });
  const bool after = std::any_of(lines.begin(), lines.end(),
                                 [&ruler](const GraduationEdgeLine& l) { return l.x_m > ruler.pitch_m; });
  if (!before || !after) return std::nullopt;
  if (lines.empty()) return std::nullopt;
  for (const GraduationEdgeLine& line : PairEdges(ruler, fits)) lines.push_back(line);
  std::string why;
  const auto all = OrientationFromLines(state.camera, lines, LineOf(fits.edge), fits.frame.along, fits.frame.across,
                                        kMinVanishingSpanPitches * ruler.pitch_m, &why);
  if (!all) return std::nullopt;
  SidePlane side{ReadInPlane(state.camera, ruler, fits, *all, distance_m), static_cast<int>(lines.size())};
  if (!Usable(side.reading)) return std::nullopt;
  return side;
}

// The lines of the result (for drawing) and its quality, from the fits and the state's ViSP lines.
void Describe(const MeasurerState& state, const FrameFits& fits, const std::array<StepFit, 2>& near_edges,
              RulerMeasurement* out) {
  const StepFit& edge = fits.edge;
  const Eigen::Vector2d centre = state.principal_point();
  out->lines.push_back(Drawn(edge, state.ideal, MeasuredLine::Role::kStraightEdge, 0, &state.edge));
  double blur_sum = edge.blur_sigma_px, square_sum = edge.residual_rms_grey * edge.residual_rms_grey * edge.samples;
  int samples = edge.samples;
  int sites = state.edge.site_count();
  int scanlines_used = edge.scanlines_used, scanlines = edge.scanlines_used + edge.scanlines_rejected;
  for (std::size_t i = 0; i < 2; ++i) {
    const std::array<StepFit, 2>& edges = fits.graduations[i];
    const int k = state.pair[i].index;
    out->lines.push_back(Drawn(edges[0], state.ideal, MeasuredLine::Role::kLowerEdge, k, &state.pair[i].lower));
    out->lines.push_back(Drawn(edges[1], state.ideal, MeasuredLine::Role::kUpperEdge, k, &state.pair[i].upper));
    MeasuredLine centre_line = Drawn(edges[0], state.ideal, MeasuredLine::Role::kCentre, k, nullptr);
    centre_line.begin_px = state.ideal.Raw(0.5 * (edges[0].begin_px + edges[1].begin_px));
    centre_line.end_px = state.ideal.Raw(0.5 * (edges[0].end_px + edges[1].end_px));
    out->lines.push_back(centre_line);
    for (const StepFit& fit : edges) {
      scanlines_used += fit.scanlines_used;
      scanlines += fit.scanlines_used + fit.scanlines_rejected;
      blur_sum += fit.blur_sigma_px;
      square_sum += fit.residual_rms_grey * fit.residual_rms_grey * fit.samples;
      samples += fit.samples;
    }
    sites += state.pair[i].lower.site_count() + state.pair[i].upper.site_count();
  }
  out->quality.residual_rms_grey = std::sqrt(square_sum / samples);
  out->quality.blur_sigma_px = blur_sum / 5.0;
  out->quality.contrast_grey = 0.5 * (near_edges[0].bright_grey - near_edges[0].dark_grey +
                                      near_edges[1].bright_grey - near_edges[1].dark_grey);
  out->quality.sites = sites;
  out->quality.samples = samples;
  out->quality.along_sigma_px = std::sqrt(CentreDistanceVariance(near_edges, centre));
  out->quality.edge_sigma_px = std::sqrt(edge.SignedDistanceVariance(centre));
  out->quality.rotation_sigma_rad = std::sqrt(edge.covariance(1, 1));
  out->quality.score = static_cast<double>(scanlines_used) / scanlines *
                       std::min(1.0, kCleanSigmaPx / out->quality.along_sigma_px);
}

}  // namespace

RulerMeasurement MeasureTrackedLines(MeasurerState* state, const cv::Mat& image, const vpImage<unsigned char>& view,
                                     const MeasurementPrior& prior, bool tracked) {
  const RulerSpec& ruler = state->ruler;
  const CameraModel& camera = state->camera;
  const MeasurementOptions& options = state->options;
  const Eigen::Vector2d centre = state->principal_point();
  state->tracking = false;  // until this frame is measured

  // The lengths of the tracked graduations, read again: after a step other graduations sit where the lines are,
  // and a fit window must not run past a graduation's end.
  {
    const RulerInImage& frame = state->frame;
    const double b = frame.edge_b + (ruler.mark_start_m + 0.5 * ruler.minor_length_m) * frame.px_per_m;
    for (TrackedGraduation& g : state->pair) {
      g.length_m = ProbeGraduationLength(image, ruler, frame, CentreA(frame, g, b), options.min_edge_contrast_grey)
                       .value_or(ruler.minor_length_m);
    }
  }

  // The fits; when the principal point has moved past the tracked pair, once more on the pair around it now.
  FrameFits fits;
  for (int attempt = 0;; ++attempt) {
    if (auto rejected = FitFrame(*state, image, tracked, &fits)) return *rejected;
    const double d0 = CentreDistance(fits.graduations[0], centre);
    const double d1 = CentreDistance(fits.graduations[1], centre);
    const double pitch_px = d0 - d1;
    // Two fits on one graduation, or on graduations two apart: not the pair that was tracked.
    if (!(std::abs(pitch_px / state->frame.pitch_px - 1.0) < 0.2)) {
      return Failure(MeasurementStatus::kLostTrack,
                     "the tracked graduations are " + Fixed(pitch_px, 1) + " px apart, the pitch is " +
                         Fixed(state->frame.pitch_px, 1) + " px",
                     tracked);
    }
    // The pair is kept while c lies between its graduations or within a quarter pitch beyond one of them: then the
    // graduation nearest c is one of the pair, in the image and in the ruler plane alike (under a tilt their
    // distances differ by far less than a quarter pitch). Beyond that the lines move on to the pair around c, so
    // that a tracked line never keeps a graduation that is not the nearest. A pair seeded just now on the far side
    // of the nearest graduation (the one towards c could not be seeded, or the ruler ends there) need only hold
    // the nearest.
    const double from_first = d0 / pitch_px;  // c from pair[0] towards pair[1], pitches
    const bool around_c = from_first >= -kPairReachPitches && from_first <= 1.0 + kPairReachPitches;
    const bool holds_nearest = std::min(std::abs(d0), std::abs(d1)) < 0.5 * pitch_px;
    if (attempt == 0 ? around_c : holds_nearest) break;
    if (attempt > 0) {
      return Failure(MeasurementStatus::kLostTrack, "the graduation nearest the image centre is not where expected",
                     tracked);
    }
    // The graduation nearest the principal point now is `pitches` after pair[0].
    const int pitches = static_cast<int>(std::lround(d0 / pitch_px));
    RulerInImage moved = fits.frame;
    const double b_reference = moved.edge_b + (ruler.mark_start_m + 0.5 * ruler.minor_length_m) * moved.px_per_m;
    const double nearest_a = CentreA(moved, state->pair[0], b_reference) + pitches * moved.pitch_px;
    std::string why;
    if (!SeedAround(state, image, view, moved, nearest_a, state->pair[0].index + pitches, &why)) {
      return Failure(MeasurementStatus::kLostTrack, "moving on to the next graduation: " + why, tracked);
    }
  }

  RulerMeasurement out;
  out.tracked = tracked;
  const StepFit& edge = fits.edge;
  const double pitch_px = CentreDistance(fits.graduations[0], centre) - CentreDistance(fits.graduations[1], centre);

  // The four graduation edges step between the same two reflectances: one with far less contrast than the others
  // was fitted over something else in part (a window past a graduation's end, a shadow).
  double strongest = 0.0;
  for (const std::array<StepFit, 2>& edges : fits.graduations) {
    for (const StepFit& fit : edges) strongest = std::max(strongest, fit.bright_grey - fit.dark_grey);
  }
  for (std::size_t i = 0; i < 2; ++i) {
    for (const StepFit& fit : fits.graduations[i]) {
      if (fit.bright_grey - fit.dark_grey < 0.6 * strongest) {
        return Failure(MeasurementStatus::kLostTrack,
                       GraduationName(state->pair[i].index) + ": an edge with " +
                           Fixed(fit.bright_grey - fit.dark_grey, 0) + " grey levels of contrast, the others " +
                           Fixed(strongest, 0),
                       tracked);
      }
    }
  }

  // Graduation widths: a fit that found two edges of different graduations, or a blob, is not a graduation.
  const double nominal_width_px = ruler.line_width_m * pitch_px / ruler.pitch_m;
  for (std::size_t i = 0; i < 2; ++i) {
    const std::array<StepFit, 2>& edges = fits.graduations[i];
    const Eigen::Vector2d middle = 0.5 * (edges[0].begin_px + edges[0].end_px);
    const double width = -edges[0].SignedDistance(middle) - edges[1].SignedDistance(middle);
    if (std::abs(width / nominal_width_px - 1.0) > options.max_width_error) {
      return Failure(MeasurementStatus::kLostTrack,
                     GraduationName(state->pair[i].index) + " is " + Fixed(width, 2) + " px wide, nominal " +
                         Fixed(nominal_width_px, 2) + " px",
                     tracked);
    }
  }

  // The ruler plane, and c's offsets in it: tilted as the lines say, or perpendicular when the options say so.
  std::optional<RulerOrientation> orientation;
  if (options.estimate_tilt) {
    std::string why;
    orientation = OrientationFromLines(camera, PairEdges(ruler, fits), LineOf(edge), fits.frame.along,
                                       fits.frame.across, kMinVanishingSpanPitches * ruler.pitch_m, &why);
    if (!orientation) return Failure(MeasurementStatus::kLostTrack, why, tracked);
  } else {
    orientation = PerpendicularOrientation(camera, fits.frame.along);
  }
  // The plane of the frames before, when the prior promises that the camera has only translated since the last one
  // and this frame's pair agrees with it: then the side graduations are not fitted again (only the check's two side
  // edges, below). A pair that disagrees (the orientation changed after all) gets this frame's own plane, side
  // graduations included.
  const RulerOrientation pair_orientation = *orientation;
  const bool carries = options.estimate_tilt && options.fit_side_graduations;
  std::optional<CarriedCheck> carried_check;
  int carried_frames = 0;
  if (carries && prior.same_orientation && state->carried.frames > 0) {
    const Eigen::Vector3d carried_axis = state->carried.axis();
    const double edge_px_now = edge.SignedDistance(centre);
    const PlaneReading pair_reading = ReadInPlane(camera, ruler, fits, *orientation, prior.distance_m);
    const double distance_over_edge = pair_reading.distance_m / std::max(std::abs(pair_reading.edge_m), 1e-4);
    carried_check = CheckCarried(camera, fits, pitch_px, edge_px_now, distance_over_edge,
                                 orientation->axis_in_ruler(), state->carried);
    carried_check->agrees = carried_check->agrees && Usable(pair_reading);  // no pair plane: nothing checks it
    std::string why;
    const std::optional<RulerOrientation> carried =
        tracked && carried_check->agrees
            ? OrientationFromAxis(camera, carried_axis, LineOf(edge), fits.frame.along, &why)
            : std::nullopt;
    if (carried && Usable(ReadInPlane(camera, ruler, fits, *carried, prior.distance_m))) {
      orientation = carried;
      carried_frames = state->carried.frames;
    }
  }
  PlaneReading reading = ReadInPlane(camera, ruler, fits, *orientation, prior.distance_m);
  if (!Usable(reading)) {
    return Failure(MeasurementStatus::kLostTrack, "the fitted lines do not make a ruler plane in front of the camera",
                   tracked);
  }
  int tilt_lines = options.estimate_tilt ? 4 : 0;
  // The graduations in view are numbered from the one of the pair nearest c in this ruler plane (the image's
  // distances differ from the plane's under a tilt).
  const std::size_t numbered_from = NearerOfPair(reading);
  const bool body_brighter = ruler.reflectance_body >= ruler.reflectance_beyond_edge;
  const double edge_px = (body_brighter ? 1.0 : -1.0) * edge.SignedDistance(centre);
  const double along_m = reading.along_m[numbered_from];

  // The lengths of the graduations in view, numbered from there, say which graduation it is.
  RulerInImage frame = fits.frame;
  frame.pitch_px = pitch_px;
  // Lengths and fit windows run across the ruler: its scale across at c, which a tilt about the ruler's x shrinks
  // by its cosine (the pitch gives the scale along).
  frame.px_per_m = options.estimate_tilt ? AcrossScale(camera, reading) : pitch_px / ruler.pitch_m;
  const double b_reference = frame.edge_b + (ruler.mark_start_m + 0.5 * ruler.minor_length_m) * frame.px_per_m;
  const double near_a = CentreA(frame, state->pair[numbered_from], b_reference);
  auto graduation = [&](int j) {
    if (options.estimate_tilt) {
      return FrameAlongGraduation(camera, state->ideal, ruler, reading, j * ruler.pitch_m - along_m);
    }
    return FrameAlong{frame, near_a + j * frame.pitch_px};
  };
  const GraduationsInView in_view =
      ReadLengths(image, ruler, pitch_px, graduation, options.min_edge_contrast_grey);
  const std::vector<LengthObservation>& observations = in_view.lengths;
  const ExpectedPosition expected = ExpectedAxis(*state, prior);
  std::optional<double> expected_index;
  if (expected.axis_x_m) expected_index = (*expected.axis_x_m - along_m) / ruler.pitch_m;
  const IndexDecision decision = DecideGraduationIndex(ruler, observations, expected_index);
  if (!decision.ok) return Failure(MeasurementStatus::kIndexUncertain, decision.problem, tracked);
  int decided = decision.index;  // of graduation numbered_from
  int period = decision.period;
  if (period == 0 && expected.period > 0) {
    period = expected.period;
    decided = Modulo(decided, period);
  }
  const int first = decided - static_cast<int>(numbered_from);  // pair[0]'s

  // A carried plane is checked against one edge of a graduation far out on either side (the pair cannot see a change
  // of the tilt about the ruler's y that costs a micrometre, ruler_side_graduations.h): a plane that disagrees is
  // replaced by this frame's own.
  std::optional<Eigen::Vector3d> checked_axis;  // of a carried frame, from the pair and the check's side edges
  if (carried_frames > 0) {
    const std::optional<SidePlane> check = FitSidePlane(*state, image, fits, reading, first, period, prior.distance_m, true);
    if (check && Confirms(check->reading.orientation.axis_in_ruler(), state->carried)) {
      tilt_lines = check->lines;
      checked_axis = check->reading.orientation.axis_in_ruler();
    } else {
      carried_frames = 0;
      carried_check->agrees = false;
      reading = ReadInPlane(camera, ruler, fits, pair_orientation, prior.distance_m);
    }
  }
  // The tilt about the ruler's x from the graduations' convergence over the image's width (ruler_side_graduations.h).
  if (options.estimate_tilt && options.fit_side_graduations && carried_frames == 0) {
    if (const std::optional<SidePlane> side =
            FitSidePlane(*state, image, fits, reading, first, period, prior.distance_m, false)) {
      reading = side->reading;
      tilt_lines = side->lines;
    }
  }
  // Given t, the pair's spacing in the plane must be the ruler's pitch (checked in the final plane: at large tilts
  // the pair's own is off by several per cent).
  if (prior.distance_m) {
    const double mismatch = reading.pitch_m / ruler.pitch_m - 1.0;
    if (std::abs(mismatch) > options.max_scale_mismatch) {
      return Failure(MeasurementStatus::kScaleMismatch,
                     "the graduations are " + Fixed(pitch_px, 2) + " px apart, but the camera and t = " +
                         Fixed(1e3 * reading.distance_m, 3) + " mm predict " +
                         Fixed(pitch_px * ruler.pitch_m / reading.pitch_m, 2) + " px (wrong distance or camera file?)",
                     tracked);
    }
  }
  const Eigen::Vector3d ruler_x = reading.orientation.R_camera_ruler.col(0);
  // The graduation nearest c in the final plane: numbered_from, unless c lies within a hair (the planes' difference)
  // of the pair's midpoint and the side graduations' plane moved it across.
  const std::size_t nearest = NearerOfPair(reading);
  const int shift = static_cast<int>(nearest) - static_cast<int>(numbered_from);  // its number in the view
  const int index = period > 0 ? Modulo(first + static_cast<int>(nearest), period) : first + static_cast<int>(nearest);
  const std::array<StepFit, 2>& near_edges = fits.graduations[nearest];

  // The result.
  out.status = MeasurementStatus::kOk;
  out.reason.clear();
  out.graduation = index;
  out.graduation_period = period;
  out.index_note = decision.note;
  out.along_px = CentreDistance(near_edges, centre);
  out.edge_px = edge_px;
  // The image of the ruler's +x at c.
  out.rotation_rad = std::atan2(camera.fy_px * ruler_x.y(), camera.fx_px * ruler_x.x());
  out.along_m = reading.along_m[nearest];
  out.edge_m = reading.edge_m;
  out.distance_m = reading.distance_m;
  out.distance_from_pitch = reading.distance_from_pitch;
  out.pitch_px = pitch_px;
  out.metres_per_px = reading.pitch_m / pitch_px;
  out.axis_in_ruler = reading.orientation.axis_in_ruler();
  out.tilt_rad = reading.orientation.tilt_rad();
  out.tilt_lines = tilt_lines;
  out.plane_carried_frames = carried_frames;
  for (const LengthObservation& seen : observations) {
    if (seen.relative == shift && GraduationLength(ruler, index) == seen.length_m) out.kind = KindOf(ruler, index);
  }
  for (const auto& [j, point] : in_view.centres) {
    SeenGraduation seen;
    seen.graduation = decided + j;
    seen.centre_px = point;
    for (const LengthObservation& o : observations) {
      if (o.relative == j && GraduationLength(ruler, decided + j) == o.length_m) seen.kind = KindOf(ruler, decided + j);
    }
    out.graduations.push_back(seen);
  }

  state->pair[0].index = first;
  state->pair[1].index = first + 1;
  Describe(*state, fits, near_edges, &out);

  // For the next frame. ViSP's sites sit on whole pixels and may creep along a blurred step; a line that has come
  // more than kMaxDriftPx from its fitted edge starts again on it, so that the fit windows stay centred.
  auto keep_on_fit = [&](MovingEdgeLine* line, const StepFit& fit, vpMe* me, int min_sites) {
    const Eigen::Vector2d middle = state->ideal.Raw(fit.anchor_px);
    if (std::abs(line->normal().dot(middle) - line->offset()) <= kMaxDriftPx) return true;
    std::string why;
    return line->Start(view, me, state->ideal.Raw(fit.begin_px), state->ideal.Raw(fit.end_px), min_sites, &why);
  };
  bool lines_kept = keep_on_fit(&state->edge, edge, &state->edge_me, kMinSitesEdge);
  for (std::size_t i = 0; i < 2; ++i) {
    TrackedGraduation& g = state->pair[i];
    lines_kept = lines_kept &&
                 keep_on_fit(&g.lower, fits.graduations[i][0], &state->graduation_me, kMinSitesGraduation) &&
                 keep_on_fit(&g.upper, fits.graduations[i][1], &state->graduation_me, kMinSitesGraduation);
  }
  state->frame = frame;
  state->blur_px = out.quality.blur_sigma_px;
  state->axis_x_m = index * ruler.pitch_m + out.along_m;
  state->period = period;
  state->tracking = lines_kept;
  // The plane to carry to the next frames: a carried frame's check plane joins the mean, weighted by its noise (which
  // averages the carried plane down along a line); a side-fitted one joins it when the orientation is the same as
  // theirs (promised and checked), and starts it afresh otherwise; without a side-fitted plane for a new orientation
  // there is nothing to carry.
  if (checked_axis) {
    state->carried.Add(*checked_axis, kCheckAboutXSigmaRad, kCheckAboutYSigmaRad);
  } else if (carries) {
    if (!(carried_check && carried_check->agrees)) state->carried.Clear();
    if (tilt_lines > 4) state->carried.Add(out.axis_in_ruler, kSideFittedAxisSigmaRad, kSideFittedAxisSigmaRad);
  }
  return out;
}

}  // namespace rmc::vision::detail
