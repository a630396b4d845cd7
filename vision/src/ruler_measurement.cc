#include "rmc/vision/ruler_measurement.h"

#include <cmath>
#include <sstream>

#include "ruler_measurement_state.h"

namespace rmc::vision {

using detail::MeasurerState;

const char* StatusName(MeasurementStatus status) {
  switch (status) {
    case MeasurementStatus::kOk: return "ok";
    case MeasurementStatus::kBlank: return "blank";
    case MeasurementStatus::kSaturated: return "saturated";
    case MeasurementStatus::kBlurred: return "blurred";
    case MeasurementStatus::kEdgeNotFound: return "edge_not_found";
    case MeasurementStatus::kTooFewGraduations: return "too_few_graduations";
    case MeasurementStatus::kOccluded: return "occluded";
    case MeasurementStatus::kLostTrack: return "lost_track";
    case MeasurementStatus::kScaleMismatch: return "scale_mismatch";
    case MeasurementStatus::kIndexUncertain: return "index_uncertain";
  }
  return "unknown";
}

std::optional<std::string> MeasurementOptions::Problem() const {
  auto message = [](const char* key, const std::string& problem, double got) {
    std::ostringstream text;
    text << key << ": " << problem << ", got " << got;
    return text.str();
  };
  auto positive = [](double value) { return std::isfinite(value) && value > 0.0; };
  if (search_range_px < 1 || search_range_px > 50) return message("search_range_px", "must be 1..50", search_range_px);
  if (!(site_step_px >= 2.0 && site_step_px <= 100.0)) return message("site_step_px", "must be 2..100", site_step_px);
  if (!(edge_site_step_px >= 2.0 && edge_site_step_px <= 200.0)) {
    return message("edge_site_step_px", "must be 2..200", edge_site_step_px);
  }
  if (mask_size_px < 3 || mask_size_px > 15 || mask_size_px % 2 == 0) {
    return message("mask_size_px", "must be odd, 3..15", mask_size_px);
  }
  if (!positive(min_edge_contrast_grey) || min_edge_contrast_grey > 255.0) {
    return message("min_edge_contrast_grey", "must be in (0, 255]", min_edge_contrast_grey);
  }
  if (!(edge_half_length_px >= 20.0)) return message("edge_half_length_px", "must be at least 20", edge_half_length_px);
  if (graduation_scanline_step < 1) {
    return message("graduation_scanline_step", "must be positive", graduation_scanline_step);
  }
  if (edge_scanline_step < 1) return message("edge_scanline_step", "must be positive", edge_scanline_step);
  if (!(end_margin_px >= 0.0 && std::isfinite(end_margin_px))) {
    return message("end_margin_px", "must be finite and not negative", end_margin_px);
  }
  if (min_graduations < 2) return message("min_graduations", "must be at least 2", min_graduations);
  if (!positive(max_blur_sigma_px)) return message("max_blur_sigma_px", "must be positive", max_blur_sigma_px);
  if (!(max_clipped_fraction >= 0.0 && max_clipped_fraction <= 1.0)) {
    return message("max_clipped_fraction", "must be in [0, 1]", max_clipped_fraction);
  }
  if (!(min_scanline_fraction > 0.0 && min_scanline_fraction <= 1.0)) {
    return message("min_scanline_fraction", "must be in (0, 1]", min_scanline_fraction);
  }
  if (!positive(max_scale_mismatch)) return message("max_scale_mismatch", "must be positive", max_scale_mismatch);
  if (!positive(max_width_error)) return message("max_width_error", "must be positive", max_width_error);
  if (first_axis_x_m && !std::isfinite(*first_axis_x_m)) {
    return message("first_axis_x_m", "must be finite", *first_axis_x_m);
  }
  return std::nullopt;
}

namespace detail {

namespace {

RulerSpec Checked(RulerSpec ruler) {
  if (const auto problem = RulerProblem(ruler)) throw std::invalid_argument("ruler measurement: ruler " + *problem);
  return ruler;
}
CameraModel Checked(CameraModel camera) {
  if (const auto problem = CameraProblem(camera)) throw std::invalid_argument("ruler measurement: camera " + *problem);
  return camera;
}
MeasurementOptions Checked(MeasurementOptions options) {
  if (const auto problem = options.Problem()) throw std::invalid_argument("ruler measurement: option " + *problem);
  return options;
}

}  // namespace

MeasurerState::MeasurerState(RulerSpec ruler_in, CameraModel camera_in, MeasurementOptions options_in)
    : ruler(Checked(std::move(ruler_in))),
      camera(Checked(std::move(camera_in))),
      options(Checked(std::move(options_in))),
      ideal(camera) {
  ConfigureMovingEdges(&graduation_me, options.search_range_px, options.site_step_px, options.mask_size_px,
                       options.min_edge_contrast_grey);
  ConfigureMovingEdges(&edge_me, options.search_range_px, options.edge_site_step_px, options.mask_size_px,
                       options.min_edge_contrast_grey);
}

ExpectedPosition ExpectedAxis(const MeasurerState& state, const MeasurementPrior& prior) {
  ExpectedPosition out;
  if (prior.axis_x_m) {
    out.axis_x_m = prior.axis_x_m;
    out.from_motion = state.axis_x_m.has_value();
  } else if (state.axis_x_m) {
    // The steps since the last measured frame, or no motion at all when the prior says nothing.
    out.axis_x_m = *state.axis_x_m + state.unmeasured_step_m + prior.step_x_m.value_or(0.0);
    out.period = state.period;
    out.from_motion = prior.step_x_m.has_value() || state.unmeasured_step_m != 0.0;
  } else if (state.options.first_axis_x_m) {
    out.axis_x_m = state.options.first_axis_x_m;
  }
  return out;
}

RulerMeasurement Failure(MeasurementStatus status, const std::string& reason, bool tracked) {
  RulerMeasurement out;
  out.status = status;
  out.reason = reason;
  out.tracked = tracked;
  return out;
}

}  // namespace detail

struct RulerMeasurer::State : MeasurerState {
  using MeasurerState::MeasurerState;
};

namespace {

void CheckImage(const cv::Mat& image, const CameraModel& camera) {
  if (image.empty()) throw MeasurementInputError("image is empty");
  if (image.type() != CV_8UC1) {
    throw MeasurementInputError("image must be 8-bit single channel (CV_8UC1), got depth " +
                                std::to_string(image.depth()) + " with " + std::to_string(image.channels()) +
                                " channels");
  }
  if (image.cols != camera.width_px || image.rows != camera.height_px) {
    throw MeasurementInputError("image is " + std::to_string(image.cols) + " x " + std::to_string(image.rows) +
                                " px but camera '" + camera.name + "' is " + std::to_string(camera.width_px) + " x " +
                                std::to_string(camera.height_px));
  }
}

// ViSP reads the pixels in place, which needs one continuous block.
cv::Mat Continuous(const cv::Mat& image) { return image.isContinuous() ? image : image.clone(); }

void CheckPrior(const MeasurementPrior& prior) {
  if (prior.axis_x_m && !std::isfinite(*prior.axis_x_m)) throw std::invalid_argument("prior axis_x_m is not finite");
  if (prior.step_x_m && !std::isfinite(*prior.step_x_m)) throw std::invalid_argument("prior step_x_m is not finite");
  if (prior.distance_m && !(std::isfinite(*prior.distance_m) && *prior.distance_m > 0.0)) {
    throw std::invalid_argument("prior distance_m must be positive and finite");
  }
}

RulerMeasurement DetectFrame(MeasurerState& state, const cv::Mat& input, const MeasurementPrior& prior) {
  state.tracking = false;
  const cv::Mat image = Continuous(input);
  const detail::VispView view(image.data, image.rows, image.cols);

  detail::DetectionSettings settings;
  settings.min_contrast_grey = state.options.min_edge_contrast_grey;
  settings.min_graduations = state.options.min_graduations;
  // The pitch the camera and the displacement sensor predict: detection then looks for that period only (within
  // +-25 %, which covers any tilt the measurement accepts).
  if (prior.distance_m) settings.expected_pitch_px = state.camera.fx_px * state.ruler.pitch_m / *prior.distance_m;
  const detail::RulerDetection detection = detail::DetectRuler(image, state.ruler, state.principal_point(), settings);
  if (detection.status != MeasurementStatus::kOk) return detail::Failure(detection.status, detection.reason, false);

  // The detected graduation nearest the principal point, and a neighbour.
  const detail::RulerInImage& frame = detection.frame;
  const detail::DetectedGraduation* nearest = nullptr;
  for (const detail::DetectedGraduation& g : detection.graduations) {
    if (g.relative == 0) nearest = &g;
  }
  const double centre_a = frame.A(state.principal_point());
  if (nearest == nullptr || std::abs(nearest->a - centre_a) > 0.6 * frame.pitch_px) {
    return detail::Failure(MeasurementStatus::kOccluded, "no graduation found next to the image centre (occluded?)",
                           false);
  }
  std::string why;
  if (!detail::SeedAround(&state, image, view.image(), frame, nearest->a, 0, &why)) {
    return detail::Failure(MeasurementStatus::kOccluded, why, false);
  }
  return detail::MeasureTrackedLines(&state, image, view.image(), prior, false);
}

RulerMeasurement TrackFrame(MeasurerState& state, const cv::Mat& input, const MeasurementPrior& prior) {
  if (!state.tracking) return detail::Failure(MeasurementStatus::kLostTrack, "no previous frame to track from", true);
  const cv::Mat image = Continuous(input);
  const detail::VispView view(image.data, image.rows, image.cols);

  // A commanded motion moves the image of the ruler by a whole number of pitches (the same lines, renumbered) and a
  // remainder (the lines themselves move): beyond ViSP's reach, the lines start again where they should now be.
  const detail::ExpectedPosition expected = detail::ExpectedAxis(state, prior);
  double remainder_px = 0.0;
  if (expected.from_motion && expected.axis_x_m && state.axis_x_m) {
    const double motion_pitches = (*expected.axis_x_m - *state.axis_x_m) / state.ruler.pitch_m;
    const long whole = std::lround(motion_pitches);
    state.pair[0].index += static_cast<int>(whole);
    state.pair[1].index += static_cast<int>(whole);
    remainder_px = (motion_pitches - static_cast<double>(whole)) * state.frame.pitch_px;
  }
  std::string why;
  if (std::abs(remainder_px) > 0.5 * state.options.search_range_px) {
    detail::RulerInImage moved = state.frame;
    // c moving by +dx moves the ruler's image by -dx along its x direction.
    const double a0 = 0.5 * (moved.A(state.pair[0].lower.Project(state.principal_point())) +
                             moved.A(state.pair[0].upper.Project(state.principal_point()))) -
                      remainder_px;
    const int first = state.pair[0].index;
    if (!detail::SeedLines(&state, image, view.image(), moved, a0, &why)) {
      state.tracking = false;
      return detail::Failure(MeasurementStatus::kLostTrack, why, true);
    }
    state.pair[0].index = first;
    state.pair[1].index = first + 1;
  } else {
    const int min_sites = 4;
    bool ok = state.edge.Track(view.image(), min_sites, &why);
    for (detail::TrackedGraduation& g : state.pair) {
      ok = ok && g.lower.Track(view.image(), min_sites, &why) && g.upper.Track(view.image(), min_sites, &why);
    }
    if (!ok) {
      state.tracking = false;
      return detail::Failure(MeasurementStatus::kLostTrack, why, true);
    }
  }
  return detail::MeasureTrackedLines(&state, image, view.image(), prior, true);
}

// A commanded step told for a frame that could not be measured still happened: it is added to the next one's.
RulerMeasurement Accounted(MeasurerState& state, const MeasurementPrior& prior, RulerMeasurement measured) {
  if (measured.ok()) {
    state.unmeasured_step_m = 0.0;
  } else if (prior.step_x_m) {
    state.unmeasured_step_m += *prior.step_x_m;
  }
  return measured;
}

}  // namespace

RulerMeasurer::RulerMeasurer(RulerSpec ruler, CameraModel camera, MeasurementOptions options)
    : state_(std::make_unique<State>(std::move(ruler), std::move(camera), std::move(options))) {}
RulerMeasurer::~RulerMeasurer() = default;
RulerMeasurer::RulerMeasurer(RulerMeasurer&&) noexcept = default;
RulerMeasurer& RulerMeasurer::operator=(RulerMeasurer&&) noexcept = default;

const RulerSpec& RulerMeasurer::ruler() const { return state_->ruler; }
const CameraModel& RulerMeasurer::camera() const { return state_->camera; }

void RulerMeasurer::Reset() {
  state_->tracking = false;
  state_->axis_x_m.reset();
  state_->period = 0;
  state_->unmeasured_step_m = 0.0;
  state_->blur_px = 1.0;
  state_->carried.Clear();
}

RulerMeasurement RulerMeasurer::Detect(const cv::Mat& image, const MeasurementPrior& prior) {
  CheckImage(image, state_->camera);
  CheckPrior(prior);
  return Accounted(*state_, prior, DetectFrame(*state_, image, prior));
}

RulerMeasurement RulerMeasurer::Track(const cv::Mat& image, const MeasurementPrior& prior) {
  CheckImage(image, state_->camera);
  CheckPrior(prior);
  return Accounted(*state_, prior, TrackFrame(*state_, image, prior));
}

RulerMeasurement RulerMeasurer::Measure(const cv::Mat& image, const MeasurementPrior& prior) {
  CheckImage(image, state_->camera);
  CheckPrior(prior);
  MeasurerState& state = *state_;
  if (!state.tracking) return Accounted(state, prior, DetectFrame(state, image, prior));
  const RulerMeasurement tracked = TrackFrame(state, image, prior);
  if (tracked.ok()) return Accounted(state, prior, tracked);
  // Tracking failed: try afresh, and report why tracking failed if detection fails too.
  RulerMeasurement detected = DetectFrame(state, image, prior);
  detected.reason = detected.ok() ? "detected afresh, tracking failed: " + tracked.reason
                                  : detected.reason + " (tracking: " + tracked.reason + ")";
  return Accounted(state, prior, detected);
}

}  // namespace rmc::vision
