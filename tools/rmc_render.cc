// rmc-render: the image the synthetic ruler camera (vision/include/rmc/vision/ruler_camera.h) sees at one pose of
// the camera over the ruler, and optionally its exact truth as JSON (docs/vision.md, "Synthetic ruler camera").
// Exit codes: 0 done, 1 failure (a file that cannot be written), 2 bad input.
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "cli_common.h"
#include "finite_output.h"
#include "library_logs.h"
#include "vision_inputs.h"
#include "rmc/core/rigid_transform.h"
#include "rmc/vision/camera_file.h"
#include "rmc/vision/output_files.h"
#include "rmc/vision/ruler_camera.h"
#include "rmc/vision/vision_files.h"

namespace rmc {
namespace {

constexpr double kPi = 3.14159265358979323846;
using cli::BadInput;
using vision::RenderOptions;

struct Options {
  std::string ruler_path;
  std::string camera_path;
  std::vector<double> pose;  // x_mm y_mm z_mm roll_deg pitch_deg yaw_deg
  std::string image_path;
  std::string truth_path;
  double blur_px = 0.0;
  std::optional<double> noise_grey;
  bool no_shot_noise = false;
  std::uint64_t seed = 1;
  int supersample = 0;  // 0: exact area coverage
  double vignetting_power = 4.0;
  double white_grey = 250.0;
  std::optional<double> exposure_ms;
  double gain = 1.0;
  std::vector<double> motion_mm;  // dx dy dz, ruler frame
  int motion_steps = 16;
  std::vector<std::vector<double>> rectangles;  // u v half_width half_height grey
  std::vector<std::vector<double>> discs;       // u v radius grey
  bool json = false;
};

// The camera in the ruler frame: Trans(x, y, z) Rz(yaw) Ry(pitch) Rx(roll), the core's rigid_transform.h.
Eigen::Isometry3d PoseOf(const std::vector<double>& pose) {
  for (double value : pose) {
    if (!std::isfinite(value)) throw BadInput("--pose: every number must be finite");
  }
  RigidTransformParameters t;
  t.x = pose[0] / 1000.0;
  t.y = pose[1] / 1000.0;
  t.z = pose[2] / 1000.0;
  t.roll = pose[3] / 180.0 * kPi;
  t.pitch = pose[4] / 180.0 * kPi;
  t.yaw = pose[5] / 180.0 * kPi;
  const Frame<double> frame = FrameOf(t);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = frame.R;
  X.translation() = frame.p;
  return X;
}

RenderOptions RenderOptionsOf(const Options& o) {
  RenderOptions r;
  if (o.supersample > 0) {
    r.anti_aliasing = vision::AntiAliasing::kSupersampling;
    r.supersample = o.supersample;
  }
  r.blur_sigma_px = o.blur_px;
  r.vignetting_power = o.vignetting_power;
  r.white_grey = o.white_grey;
  if (o.exposure_ms) r.exposure_s = *o.exposure_ms / 1000.0;
  r.gain = o.gain;
  r.shot_noise = !o.no_shot_noise;
  r.read_noise_grey = o.noise_grey;
  if (!o.motion_mm.empty()) r.motion_m = Eigen::Vector3d(o.motion_mm[0], o.motion_mm[1], o.motion_mm[2]) / 1000.0;
  r.motion_steps = o.motion_steps;
  for (const std::vector<double>& v : o.rectangles) {
    vision::Occluder occluder;
    occluder.centre_px = {v[0], v[1]};
    occluder.half_size_px = {v[2], v[3]};
    occluder.grey = v[4];
    r.occluders.push_back(occluder);
  }
  for (const std::vector<double>& v : o.discs) {
    vision::Occluder occluder;
    occluder.shape = vision::Occluder::Shape::kDisc;
    occluder.centre_px = {v[0], v[1]};
    occluder.radius_px = v[2];
    occluder.grey = v[3];
    r.occluders.push_back(occluder);
  }
  return r;
}

nlohmann::json Point(const Eigen::Vector2d& p) { return nlohmann::json::array({p.x(), p.y()}); }

nlohmann::json LineJson(const vision::ImageLine& line) {
  nlohmann::json points = nlohmann::json::array();
  for (const Eigen::Vector2d& p : line.points_px) points.push_back(Point(p));
  return {{"ideal_line", {line.ideal_line.x(), line.ideal_line.y(), line.ideal_line.z()}},
          {"begin_ruler_m", Point(line.begin_ruler_m)},
          {"end_ruler_m", Point(line.end_ruler_m)},
          {"points_px", points}};
}

nlohmann::json TruthJson(const Options& o, const vision::RulerSpec& ruler, const vision::CameraModel& camera,
                         const vision::RenderTruth& truth) {
  nlohmann::json j;
  j["schema"] = "rmc-render-truth/1";
  j["image"] = o.image_path;
  j["ruler"] = {{"file", o.ruler_path}, {"name", ruler.name}, {"pitch_m", ruler.pitch_m}};
  j["camera"] = {{"file", o.camera_path}, {"name", camera.name}, {"width_px", camera.width_px},
                 {"height_px", camera.height_px}};
  j["seed"] = o.seed;
  j["pose"] = {{"x_mm", o.pose[0]},     {"y_mm", o.pose[1]},      {"z_mm", o.pose[2]},
               {"roll_deg", o.pose[3]}, {"pitch_deg", o.pose[4]}, {"yaw_deg", o.pose[5]}};
  nlohmann::json matrix = nlohmann::json::array();
  for (int row = 0; row < 4; ++row) {
    matrix.push_back(nlohmann::json::array());
    for (int column = 0; column < 4; ++column) matrix.back().push_back(truth.X_ruler_camera.matrix()(row, column));
  }
  j["X_ruler_camera_m"] = matrix;
  const vision::MeasurementTruth& m = truth.measurement;
  j["measurement"] = {{"axis_point_ruler_m", Point(m.axis_point_ruler_m.head<2>())},
                      {"distance_m", m.distance_m},
                      {"nearest_graduation", m.nearest_graduation},
                      {"offset_m", {m.offset_m.x(), m.offset_m.y(), m.offset_m.z()}},
                      {"rotation_rad", m.rotation_rad},
                      {"axis_point_px", Point(m.axis_point_px)}};
  j["edge"] = {{"visible", truth.edge_visible}};
  if (truth.edge_visible) j["edge"].update(LineJson(truth.edge));
  j["graduations"] = nlohmann::json::array();
  for (const vision::GraduationTruth& g : truth.graduations) {
    j["graduations"].push_back({{"index", g.index},
                                {"kind", vision::KindName(g.kind)},
                                {"major", g.major},
                                {"centre", LineJson(g.centre)},
                                {"lower_edge", LineJson(g.lower_edge)},
                                {"upper_edge", LineJson(g.upper_edge)}});
  }
  return j;
}

void CheckOutputs(const Options& o) {
  if (!vision::CanWriteImage(o.image_path)) {
    throw BadInput("--out '" + o.image_path + "': the extension names no image format that can be written (use .png)");
  }
  cli::RequireOutputsApart({{"--ruler", o.ruler_path}, {"--camera", o.camera_path}},
                           {{"--out", o.image_path}, {"--truth", o.truth_path}});
}

int Run(const Options& o) {
  CheckOutputs(o);
  const cli::RulerAndCamera inputs = cli::LoadRulerAndCamera(o.ruler_path, o.camera_path);
  const vision::RulerSpec& ruler = inputs.ruler;
  const vision::CameraModel& camera = inputs.camera;
  vision::RenderedFrame frame;
  try {
    frame = vision::RenderRulerImage(ruler, camera, PoseOf(o.pose), RenderOptionsOf(o), o.seed);
  } catch (const vision::RenderError& e) {
    throw BadInput(e.what());
  }
  const nlohmann::json truth = TruthJson(o, ruler, camera, frame.truth);
  try {
    vision::SaveImageAtomically(frame.image, o.image_path);
    if (!o.truth_path.empty()) vision::SaveTextAtomically(truth.dump(1) + "\n", o.truth_path, "truth file");
  } catch (const std::exception& e) {
    // Never an image without the truth it was asked to come with.
    if (!o.truth_path.empty()) std::remove(o.image_path.c_str());
    std::cerr << "rmc-render: " << e.what() << "\n";
    return cli::kExitFailure;
  }
  const vision::MeasurementTruth& m = frame.truth.measurement;
  if (o.json) {
    nlohmann::json summary = truth;
    summary.erase("graduations");
    summary.erase("edge");
    summary["truth_file"] = o.truth_path.empty() ? nlohmann::json(nullptr) : nlohmann::json(o.truth_path);
    summary["graduations_in_view"] = frame.truth.graduations.size();
    summary["edge_visible"] = frame.truth.edge_visible;
    cli::RequireFinite(summary, "rmc-render");
    std::cout << summary.dump(2) << "\n";
  } else {
    std::printf("wrote %s (%d x %d px)%s%s\n", o.image_path.c_str(), camera.width_px, camera.height_px,
                o.truth_path.empty() ? "" : " and ", o.truth_path.c_str());
    std::printf("axis: graduation %d, offset along %+.4f mm, across %+.4f mm, distance %.4f mm; rotation %+.4f deg\n",
                m.nearest_graduation, m.offset_m.x() * 1e3, m.offset_m.y() * 1e3, m.distance_m * 1e3,
                m.rotation_rad * 180.0 / kPi);
    std::printf("in view: %zu graduations, edge %s\n", frame.truth.graduations.size(),
                frame.truth.edge_visible ? "visible" : "not visible");
  }
  return 0;
}

// CLI11 checks the count of numbers of a repeated option only per option, not per occurrence.
void CheckGroups(const std::vector<std::vector<double>>& groups, std::size_t size, const std::string& option) {
  for (const std::vector<double>& group : groups) {
    if (group.size() != size) throw BadInput(option + ": takes " + std::to_string(size) + " numbers each time");
  }
}

int Main(int argc, char** argv) {
  cli::RouteLibraryLogs("rmc-render");  // before any library can log
  CLI::App app{"rmc-render: renders the 8-bit image the synthetic ruler camera sees at a pose, and its exact truth "
               "(docs/vision.md). Exit codes: 0 done, 1 failure (unwritable file), 2 bad input."};
  Options o;
  app.add_option("--ruler", o.ruler_path, "ruler file (config/rulers/*.yaml)")->required()->check(CLI::ExistingFile);
  app.add_option("--camera", o.camera_path, "camera file (config/cameras/*.yaml)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--pose", o.pose,
                 "X_mm Y_mm Z_mm ROLL_deg PITCH_deg YAW_deg: the camera frame in the ruler frame, "
                 "Trans(x,y,z) Rz(yaw) Ry(pitch) Rx(roll); 'X 0 50 180 0 0' looks straight down from 50 mm")
      ->required()
      ->expected(6);
  app.add_option("--out", o.image_path, "image to write (.png)")->required();
  app.add_option("--truth", o.truth_path, "also write the exact truth (JSON, docs/vision.md)");
  app.add_option("--blur-px", o.blur_px, "defocus: Gaussian sigma, px (default 0)");
  app.add_option("--noise-grey", o.noise_grey, "read noise sigma, grey levels (default: the camera file's)");
  app.add_flag("--no-shot-noise", o.no_shot_noise, "no photon shot noise");
  app.add_option("--seed", o.seed, "seed of the noise (default 1)");
  app.add_option("--supersample", o.supersample,
                 "N: N x N point samples per pixel instead of the exact area coverage (default 0 = exact)")
      ->check(CLI::Range(0, 32));
  app.add_option("--vignetting-power", o.vignetting_power, "irradiance falls as cos^n off axis (default 4, 0 = none)");
  app.add_option("--white-grey", o.white_grey,
                 "illumination: grey levels above black of a white (reflectance 1) surface on the axis (default 250)");
  app.add_option("--exposure-ms", o.exposure_ms, "exposure time, ms (default: the camera file's)");
  app.add_option("--gain", o.gain, "analogue gain (default 1)");
  app.add_option("--motion-mm", o.motion_mm, "DX DY DZ: camera motion during the exposure, ruler frame, mm")
      ->expected(3);
  app.add_option("--motion-steps", o.motion_steps, "sub-exposures of the motion blur (default 16)");
  app.add_option("--occlude-rect", o.rectangles, "U V HALF_W HALF_H GREY: a rectangle of grey over the image, px")
      ->expected(5);
  app.add_option("--occlude-disc", o.discs, "U V RADIUS GREY: a disc of grey over the image, px")->expected(4);
  app.add_flag("--json", o.json, "JSON summary on stdout");
  if (const std::optional<int> exit_code = cli::Parse(app, "rmc-render", argc, argv)) return *exit_code;
  return cli::RunReporting("rmc-render", [&] {
    CheckGroups(o.rectangles, 5, "--occlude-rect");
    CheckGroups(o.discs, 4, "--occlude-disc");
    return Run(o);
  });
}

}  // namespace
}  // namespace rmc

int main(int argc, char** argv) { return rmc::Main(argc, argv); }
