// Measuring the ruler in a camera image: where the optical axis pierces the ruler relative to the nearest
// graduation and to the straight edge, the ruler's in-plane rotation, and which graduation that is.
//
// How (docs/vision.md, "Measurement"):
//   1. first frame, or after a loss: detection with OpenCV (dominant gradient orientation, intensity projections
//      along and across the ruler) finds the straight edge, the graduations and their kinds (minor, mid, major);
//   2. ViSP moving edges (vpMeLine) follow both edges of the graduation nearest the principal point and of its
//      neighbour towards it, and the straight edge, from frame to frame; vpMeLine follows one intensity step, so a
//      graduation is two lines;
//   3. ViSP's sites are integer pixels, so each tracked line is refined by a least-squares fit of a blurred step
//      (Gaussian-blurred, linear shading along the line) to the raw pixels around it, in undistorted ("ideal")
//      pixel coordinates; outlier scanlines (occlusion, dust) are dropped. A graduation's centre line is the
//      mid-line of its two edges, which cancels any blur or threshold bias common to both;
//   4. geometry: the ruler plane's orientation from the fitted lines, c's distances in that plane from the
//      graduation's centre line and from the edge (metres at the sensor's t), the direction of the ruler's x at c,
//      the graduation's absolute index from the prior expected position and the mark pattern in view.
//
// Output convention (core/include/rmc/core/ruler_model.h, RulerOffset): the optical axis pierces the ruler plane at
// c; offset = [c_x - k pitch, c_y, t] for the graduation k nearest c. The camera may be tilted: the ruler plane's
// orientation comes from the fitted lines themselves (the graduations' convergence and the straight edge; the edges
// of the outermost graduations in view on either side sharpen it), and the offsets are distances in that plane
// (docs/vision.md, "Tilted camera").
//
// A frame that cannot be measured gets a failure status with a reason and NaN figures, never a plausible number.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "rmc/vision/camera_model.h"
#include "rmc/vision/ruler_spec.h"

namespace rmc::vision {

enum class MeasurementStatus {
  kOk,
  kBlank,               // no contrast in the image
  kSaturated,           // too many pixels clipped at 255 (or 0) where the edges are
  kBlurred,             // the edges are too soft to locate
  kEdgeNotFound,        // no straight edge in view
  kTooFewGraduations,   // fewer graduations than MeasurementOptions::min_graduations
  kOccluded,            // something hides the graduations or the edge near the image centre
  kLostTrack,           // the tracked lines no longer fit what the image shows, and detection failed too
  kScaleMismatch,       // graduation spacing disagrees with the camera and the distance t
  kIndexUncertain,      // which graduation it is cannot be decided (prior too far off, marks inconsistent)
};
const char* StatusName(MeasurementStatus status);  // "ok", "blank", "saturated", ... (as in the JSON output)

// Thrown for an image the camera cannot have taken: empty, not 8-bit single channel, not the camera's size.
class MeasurementInputError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

struct MeasurementOptions {
  // ViSP moving edges (vpMe).
  int search_range_px = 8;        // +- search along the normal for each site, frame to frame
  double site_step_px = 10.0;     // sites along a graduation edge
  double edge_site_step_px = 20.0;  // sites along the straight edge
  int mask_size_px = 5;           // ViSP convolution masks
  double min_edge_contrast_grey = 25.0;  // weakest step a site accepts (sets ViSP's likelihood threshold)

  // Sub-pixel refinement.
  double edge_half_length_px = 400.0;  // the straight edge is fitted this far either side of the centre
  int graduation_scanline_step = 2;    // every n-th scanline across a graduation edge
  int edge_scanline_step = 4;          // every n-th scanline across the straight edge
  double end_margin_px = 8.0;          // keep this far from the ends of the graduations (2-D blur at corners)

  // Acceptance.
  int min_graduations = 3;              // graduations the detection must find
  double max_blur_sigma_px = 2.5;       // softer edges: kBlurred
  double max_clipped_fraction = 0.01;   // clipped samples in a fit window: kSaturated
  double min_scanline_fraction = 0.7;   // of a line's scanlines that must fit (the rest: occluded)
  double max_scale_mismatch = 0.03;     // |measured pitch / predicted pitch - 1| when t is given
  double max_width_error = 0.3;         // |fitted graduation width / nominal - 1|

  // The camera's tilt. true: the ruler plane's orientation is estimated from the fitted lines and the offsets are
  // read in that plane; false: the view is taken as perpendicular (the conversion before the tilt was estimated,
  // off by about d / t x the tilt at a distance d from c).
  bool estimate_tilt = true;
  // Also fit both edges of one graduation far out on either side (4 more fits, 1.7 ms on the lab camera): the
  // graduations' convergence, which gives the tilt about the ruler's x axis, is then measured over the image's
  // width instead of one pitch, ten times more precisely, and their positions give the tilt about its y
  // (docs/vision.md, "Tilted camera"). Without them the tilt is noisy enough to cost 0.26 um at c_y = 2.3 mm.
  bool fit_side_graduations = true;

  // When there is no prior and no previous frame, the graduation index is known only modulo the mark period;
  // set this to where the measurement starts (the RMC teaches the camera centred on graduation 0, paper
  // section 2) to get an absolute index from the first frame.
  std::optional<double> first_axis_x_m;

  // The first problem, or nullopt.
  std::optional<std::string> Problem() const;
};

// What is known about this frame beforehand. Everything is optional.
struct MeasurementPrior {
  // Where the axis is expected to pierce the ruler, c_x (ruler frame, metres): the commanded position. Decides the
  // graduation index when it is within 0.4 pitch of the truth; up to half the mark period less half a pitch off
  // (4.5 pitches with a major mark every 10) when the marks that can be read leave one graduation within that
  // reach. Otherwise the frame is index_uncertain: for example 1.3-2.3 mm beyond the lab ruler's edge only minor
  // and longer marks can be told apart, they repeat every 5, and a prior more than half a pitch off is refused
  // (docs/vision.md, "How").
  std::optional<double> axis_x_m;
  // Alternatively the commanded step since the previous frame (c_x of this frame minus that of the last).
  std::optional<double> step_x_m;
  // The displacement sensor's distance t along the axis. Without it the scale comes from the measured pitch.
  std::optional<double> distance_m;
  // A promise: the camera has only translated relative to the ruler since the previous frame measured by this
  // measurer (a step along an RMC line: the controller keeps the orientation, the real robot's changes by ~1e-6 rad
  // a step). The ruler plane's orientation of the frames since the last change is then carried over instead of
  // fitting the side graduations again (1.8 ms): the tracked pair and one edge of a graduation far out on either
  // side (0.5 ms) check it, and a frame that disagrees with it beyond their noise (5 sigma) is measured afresh, side
  // graduations included (docs/vision.md, "Tilted camera"). false: everything is estimated from this frame alone.
  bool same_orientation = false;
};

// One line the measurement followed, for drawing and diagnosis. Pixel coordinates of the image as it is
// (distortion included).
struct MeasuredLine {
  enum class Role { kStraightEdge, kLowerEdge, kUpperEdge, kCentre };
  Role role = Role::kStraightEdge;
  int graduation = 0;                      // for graduation lines (relative index when not absolute)
  Eigen::Vector2d begin_px = Eigen::Vector2d::Zero();  // the fitted segment
  Eigen::Vector2d end_px = Eigen::Vector2d::Zero();
  std::vector<Eigen::Vector2d> sites_px;   // ViSP's moving-edge sites
  double residual_rms_grey = 0.0;
  double blur_sigma_px = 0.0;
  int scanlines_used = 0;
  int scanlines_rejected = 0;
};

// A graduation seen in the frame and the kind its length says (nullopt when its end is out of view or unclear).
struct SeenGraduation {
  int graduation = 0;
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();  // a point of its centre line, near the straight edge
  std::optional<GraduationKind> kind;
};

struct MeasurementQuality {
  double residual_rms_grey = 0.0;  // of the edge fits, all lines together
  double blur_sigma_px = 0.0;      // mean fitted blur (Gaussian sigma, pixel integration included)
  double contrast_grey = 0.0;      // bar vs body of the measured graduation
  int sites = 0;                   // ViSP sites on the tracked lines
  int samples = 0;                 // pixels in the fits
  // One standard deviation of the results, from the fits' covariance (pixel noise alone).
  double along_sigma_px = 0.0;
  double edge_sigma_px = 0.0;
  double rotation_sigma_rad = 0.0;
  // One number, 0 (useless) .. 1 (clean): the fraction of the fitted scanlines that fit, times
  // min(1, 0.005 px / along_sigma_px) (0.005 px: a clean frame at noise 2 and contrast 150, a fourth of the target).
  double score = 0.0;
};

struct RulerMeasurement {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

  MeasurementStatus status = MeasurementStatus::kLostTrack;
  // Why the frame could not be measured; for a measured frame empty, or a remark ("detected afresh, tracking
  // failed: ...").
  std::string reason = "not measured";
  bool ok() const { return status == MeasurementStatus::kOk; }
  bool tracked = false;  // from the previous frame's lines (false: detected afresh)

  // Which graduation k is nearest to c. graduation_period == 0: absolute index; > 0: known only modulo it (no
  // prior position was given), graduation is then in [0, period).
  int graduation = 0;
  int graduation_period = 0;
  std::optional<GraduationKind> kind;  // of graduation k, when its length could be seen
  std::string index_note;              // how the index was decided

  // [c_x - k pitch, c_y] in ideal pixels (distance from the principal point to graduation k's centre line and to
  // the straight edge, in the ruler's +x and +y directions) and in metres, with t.
  double along_px = kNaN;
  double edge_px = kNaN;
  double rotation_rad = kNaN;  // angle from the image u axis to the ruler's +x direction, towards +v
  double along_m = kNaN;
  double edge_m = kNaN;
  double distance_m = kNaN;  // t: the prior's, or from the measured pitch when none was given
  bool distance_from_pitch = false;
  double pitch_px = kNaN;   // measured spacing of the two tracked graduations
  double metres_per_px = kNaN;  // on the ruler along its x at c, per ideal pixel

  // The ruler plane as the image shows it: the optical axis in ruler coordinates (a unit vector, z < 0; (0, 0, -1)
  // for a perpendicular view), the tilt (angle between the axis and the ruler's normal), and how many graduation
  // edges determined it (4: the tracked pair alone, 8: with the outermost graduation on either side).
  Eigen::Vector3d axis_in_ruler = Eigen::Vector3d::Constant(kNaN);
  double tilt_rad = kNaN;
  int tilt_lines = 0;
  // 0: the plane's orientation was estimated from this frame's lines. n > 0: carried over from the n frames before
  // (MeasurementPrior::same_orientation), the weighted mean of their planes; tilt_lines is then 6, the pair's 4
  // edges and one edge a side that checked it, and rotation_rad still comes from this frame's straight edge.
  int plane_carried_frames = 0;
  Eigen::Vector3d offset_m() const { return {along_m, edge_m, distance_m}; }  // core's RulerOffset

  MeasurementQuality quality;
  std::vector<MeasuredLine> lines;
  std::vector<SeenGraduation> graduations;
};

// Measures a sequence of frames of one camera over one ruler. Not thread-safe (it keeps the tracked lines).
class RulerMeasurer {
 public:
  // Throws std::invalid_argument for an invalid ruler, camera (RulerProblem, CameraProblem) or options.
  RulerMeasurer(RulerSpec ruler, CameraModel camera, MeasurementOptions options = {});
  ~RulerMeasurer();
  RulerMeasurer(RulerMeasurer&&) noexcept;
  RulerMeasurer& operator=(RulerMeasurer&&) noexcept;

  // Tracks from the previous frame when there is one that was measured, detects afresh otherwise (or when
  // tracking fails). Throws MeasurementInputError for an image of the wrong type or size.
  RulerMeasurement Measure(const cv::Mat& image, const MeasurementPrior& prior = {});
  // Detection alone (what the first frame does), forgetting the previous frame.
  RulerMeasurement Detect(const cv::Mat& image, const MeasurementPrior& prior = {});
  // Tracking alone: kLostTrack when there is no previous frame or the lines are lost (no detection fallback).
  RulerMeasurement Track(const cv::Mat& image, const MeasurementPrior& prior = {});
  // Forgets the previous frame.
  void Reset();

  const RulerSpec& ruler() const;
  const CameraModel& camera() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace rmc::vision
