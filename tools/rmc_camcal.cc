// rmc-camcal: calibrates a camera's intrinsics from checkerboard images and writes its camera file; `rmc-camcal
// render` writes synthetic checkerboard images of a camera file, with their truth, to try it on. docs/vision.md
// ("Camera calibration") describes both.
// Exit codes: 0 done, 1 no calibration (too few images show the board, poses too similar, a file that cannot be
// written), 2 bad input (bad arguments, an unreadable image or camera file, images of another depth or size).
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <optional>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli_common.h"
#include "finite_output.h"
#include "library_logs.h"
#include "rmc/vision/camera_calibration.h"
#include "rmc/vision/camera_file.h"
#include "rmc/vision/camera_model.h"
#include "rmc/vision/checkerboard.h"
#include "rmc/vision/checkerboard_poses.h"
#include "rmc/vision/image_files.h"
#include "rmc/vision/output_files.h"

namespace rmc::vision {
namespace {

namespace fs = std::filesystem;
using cli::BadInput;

constexpr char kProgram[] = "rmc-camcal";
constexpr double kPi = 3.14159265358979323846;
double Deg(double rad) { return rad * 180.0 / kPi; }

// ---------------------------------------------------------------------------------------------------------------
// What both commands take.

struct BoardArguments {
  std::string squares = "9x6";
  double square_mm = 1.0;
  double margin_mm = -1.0;  // render only; < 0: one square
};

void AddBoardOptions(CLI::App& app, BoardArguments* board) {
  app.add_option("--board-squares", board->squares, "squares of the board, COLUMNSxROWS (9x6 has 8 x 5 inner corners)")
      ->capture_default_str();
  app.add_option("--square-mm", board->square_mm, "side of a square, mm")->capture_default_str();
}

// True when `text` is 1 to `max_digits` decimal digits; without std::regex, whose GCC 12 headers do not compile
// warning-free under the sanitizers (maybe-uninitialized).
bool IsDigits(const std::string& text, std::size_t max_digits) {
  return !text.empty() && text.size() <= max_digits &&
         std::all_of(text.begin(), text.end(), [](unsigned char c) { return std::isdigit(c) != 0; });
}

Checkerboard ParseBoard(const BoardArguments& arguments) {
  const std::size_t x = arguments.squares.find_first_of("xX");
  const std::string columns = x == std::string::npos ? "" : arguments.squares.substr(0, x);
  const std::string rows = x == std::string::npos ? "" : arguments.squares.substr(x + 1);
  if (!IsDigits(columns, 4) || !IsDigits(rows, 4)) {
    throw BadInput("--board-squares: expected COLUMNSxROWS of squares, such as 9x6, got '" + arguments.squares + "'");
  }
  Checkerboard board;
  board.squares_x = std::stoi(columns);
  board.squares_y = std::stoi(rows);
  board.square_m = arguments.square_mm / 1000.0;
  board.margin_m = arguments.margin_mm < 0.0 ? board.square_m : arguments.margin_mm / 1000.0;
  if (const std::optional<std::string> problem = CheckerboardProblem(board)) {
    throw BadInput("board (--board-squares, --square-mm, --margin-mm): " + *problem);
  }
  return board;
}

CameraFile ReadCameraArgument(const std::string& path) {
  try {
    return ReadCameraFile(path);
  } catch (const CameraFileError& error) {
    throw BadInput(error.what());
  }
}

// Today, UTC, ISO 8601.
std::string Today() {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char text[16];
  std::strftime(text, sizeof text, "%Y-%m-%d", &utc);
  return text;
}

// ---------------------------------------------------------------------------------------------------------------
// Calibrating.

struct CalibrateArguments {
  BoardArguments board;
  std::vector<std::string> images;
  std::string out_path;
  double pixel_pitch_um = 0.0;  // 0: from --sensor-from
  std::string sensor_path;      // optional
  std::string name;             // optional
  std::string date;             // optional
  int min_images = CameraCalibrationOptions{}.min_images;
  int radial_terms = CameraCalibrationOptions{}.radial_terms;
  bool no_tangential = false;
  bool json = false;
};

// What a calibration cannot measure, when no --sensor-from gives it; the written file says so in its comment.
CameraModel DefaultSensor() {
  CameraModel sensor;
  sensor.name = "camera";
  sensor.exposure_s = 1e-3;
  sensor.full_well_electrons = 20000.0;
  sensor.read_noise_grey = 1.0;
  sensor.black_level_grey = 0.0;
  return sensor;
}

// 8-bit grey; colour images are turned grey, any other depth is refused.
cv::Mat ReadImage(const std::string& path) {
  cv::Mat raw;
  try {
    // A cut or corrupt PNG or JPEG is refused, not half decoded.
    raw = vision::ReadImageFile(path);
  } catch (const vision::ImageFileError& error) {
    throw BadInput(error.what());
  }
  if (raw.depth() != CV_8U) {
    throw BadInput(path + ": is an image of OpenCV depth " + cv::depthToString(raw.depth()) +
                   "; rmc-camcal reads 8-bit images");
  }
  cv::Mat grey;
  switch (raw.channels()) {
    case 1:
      return raw;
    case 3:
      cv::cvtColor(raw, grey, cv::COLOR_BGR2GRAY);
      return grey;
    case 4:
      cv::cvtColor(raw, grey, cv::COLOR_BGRA2GRAY);
      return grey;
    default:
      throw BadInput(path + ": has " + std::to_string(raw.channels()) + " channels; rmc-camcal reads grey or colour");
  }
}

std::string SizeText(const cv::Size& size) { return std::to_string(size.width) + " x " + std::to_string(size.height); }

// The sensor from --sensor-from (read before the images, so that a bad file is told at once) or the defaults,
// with --pixel-pitch-um and --name applied; its size is checked against the images' later (SensorFor).
CameraModel Sensor(const CalibrateArguments& arguments) {
  CameraModel sensor = DefaultSensor();
  if (!arguments.sensor_path.empty()) {
    sensor = ReadCameraArgument(arguments.sensor_path).camera;
  } else if (arguments.pixel_pitch_um <= 0.0) {
    throw BadInput("give --pixel-pitch-um, or --sensor-from a camera file that has it");
  }
  if (arguments.pixel_pitch_um > 0.0) sensor.pixel_pitch_m = arguments.pixel_pitch_um / 1e6;
  if (!arguments.name.empty()) sensor.name = arguments.name;
  return sensor;
}

CameraModel SensorFor(const CalibrateArguments& arguments, CameraModel sensor, const cv::Size& image_size) {
  if (!arguments.sensor_path.empty() && cv::Size(sensor.width_px, sensor.height_px) != image_size) {
    throw BadInput(arguments.sensor_path + ": the camera is " + SizeText({sensor.width_px, sensor.height_px}) +
                   " px, the images are " + SizeText(image_size));
  }
  sensor.width_px = image_size.width;
  sensor.height_px = image_size.height;
  return sensor;
}

void CheckArguments(const CalibrateArguments& arguments) {
  if (static_cast<int>(arguments.images.size()) < arguments.min_images) {
    throw BadInput(std::to_string(arguments.images.size()) + " images given; a calibration needs at least " +
                   std::to_string(arguments.min_images) + " views of the board (--min-images)");
  }
  if (!(arguments.pixel_pitch_um >= 0.0 && std::isfinite(arguments.pixel_pitch_um))) {
    throw BadInput("--pixel-pitch-um must be positive and finite");
  }
  const std::string& date = arguments.date;
  const bool iso_date = date.size() == 10 && date[4] == '-' && date[7] == '-' && IsDigits(date.substr(0, 4), 4) &&
                        IsDigits(date.substr(5, 2), 2) && IsDigits(date.substr(8, 2), 2);
  if (!date.empty() && !iso_date) {
    throw BadInput("--date must be YYYY-MM-DD, got '" + arguments.date + "'");
  }
  std::vector<cli::NamedPath> inputs = {{"--sensor-from", arguments.sensor_path}};
  for (const std::string& image : arguments.images) inputs.push_back({"the input image", image});
  cli::RequireOutputsApart(inputs, {{"--out", arguments.out_path}});
}

std::vector<CalibrationImage> DetectAll(const CalibrateArguments& arguments, const Checkerboard& board,
                                        cv::Size* image_size) {
  std::vector<CalibrationImage> images;
  const int count = static_cast<int>(arguments.images.size());
  for (int i = 0; i < count; ++i) {
    const std::string& path = arguments.images[static_cast<std::size_t>(i)];
    const cv::Mat image = ReadImage(path);
    if (i == 0) *image_size = image.size();
    if (image.size() != *image_size) {
      throw BadInput(path + ": is " + SizeText(image.size()) + " px, but " + arguments.images[0] + " is " +
                     SizeText(*image_size) + "; all images must come from one camera");
    }
    CalibrationImage entry{path, DetectCheckerboard(image, board)};
    std::fprintf(stderr, "%s: [%d/%d] %s: %s\n", kProgram, i + 1, count, path.c_str(),
                 entry.detection.found ? (std::to_string(entry.detection.corners_px.size()) + " corners").c_str()
                                       : entry.detection.reason.c_str());
    images.push_back(std::move(entry));
  }
  return images;
}

std::string FileComment(const CalibrateArguments& arguments, const Checkerboard& board,
                        const CameraCalibrationResult& result, const std::string& date, bool sensor_is_default) {
  char line[256];
  std::snprintf(line, sizeof line, "Calibrated by rmc-camcal on %s from %d of %zu images of a checkerboard of %d x %d "
                "squares of %g mm;\nRMS reprojection error %.4f px.\n", date.c_str(), result.used_images,
                result.images.size(), board.squares_x, board.squares_y, board.square_m * 1000.0,
                result.rms_reprojection_px);
  std::string comment = line;
  for (const CalibrationImageResult& image : result.images) {
    if (!image.used) comment += "Not used: " + image.name + ": " + image.reason + "\n";
  }
  if (sensor_is_default) {
    comment += "exposure, full_well_electrons, read_noise_grey, black_level_grey are NOT calibrated: they are\n"
               "rmc-camcal's defaults; edit them, or give --sensor-from a camera file that has the right ones.\n";
  } else {
    comment += "Name, exposure and sensor noise from " + arguments.sensor_path + ".\n";
  }
  return comment;
}

nlohmann::json IntrinsicsJson(double fx, double fy, double cx, double cy, const std::array<double, 5>& d) {
  return {{"fx_px", fx},
          {"fy_px", fy},
          {"cx_px", cx},
          {"cy_px", cy},
          {"distortion", {{"k1", d[0]}, {"k2", d[1]}, {"p1", d[2]}, {"p2", d[3]}, {"k3", d[4]}}}};
}

nlohmann::json CalibrationJson(const CameraCalibrationResult& result, const Checkerboard& board,
                               const std::string& out_path) {
  nlohmann::json j;
  j["status"] = result.ok ? "ok" : "refused";
  j["message"] = result.message;
  j["board"] = {{"squares", {board.squares_x, board.squares_y}},
                {"inner_corners", {board.inner_corners_x(), board.inner_corners_y()}},
                {"square_mm", board.square_m * 1000.0}};
  j["images"] = nlohmann::json::array();
  for (const CalibrationImageResult& image : result.images) {
    nlohmann::json entry = {{"file", image.name}, {"used", image.used}};
    if (image.used) {
      entry["rms_reprojection_px"] = image.rms_reprojection_px;
      entry["tilt_deg"] = Deg(image.tilt_rad);
    } else {
      entry["reason"] = image.reason;
    }
    j["images"].push_back(entry);
  }
  j["used_images"] = result.used_images;
  if (!result.ok) return j;
  const CameraModel& c = result.camera;
  const CameraIntrinsicSigmas& s = result.sigma;
  j["camera"] = IntrinsicsJson(c.fx_px, c.fy_px, c.cx_px, c.cy_px, c.distortion);
  j["camera"]["name"] = c.name;
  j["camera"]["width_px"] = c.width_px;
  j["camera"]["height_px"] = c.height_px;
  j["camera"]["pixel_pitch_um"] = c.pixel_pitch_m * 1e6;
  j["standard_deviations"] = IntrinsicsJson(s.fx_px, s.fy_px, s.cx_px, s.cy_px, s.distortion);
  j["rms_reprojection_px"] = result.rms_reprojection_px;
  j["tilt_spread_deg"] = Deg(result.tilt_spread_rad);
  j["out"] = out_path;
  return j;
}

void PrintCalibration(const CameraCalibrationResult& result, const std::string& out_path) {
  for (const CalibrationImageResult& image : result.images) {
    if (image.used) {
      std::printf("%-32s used      rms %.4f px  tilt %5.1f deg\n", image.name.c_str(), image.rms_reprojection_px,
                  Deg(image.tilt_rad));
    } else {
      std::printf("%-32s not used: %s\n", image.name.c_str(), image.reason.c_str());
    }
  }
  if (!result.ok) return;
  const CameraModel& c = result.camera;
  const CameraIntrinsicSigmas& s = result.sigma;
  std::printf("fx_px %12.4f +- %.4f\nfy_px %12.4f +- %.4f\ncx_px %12.4f +- %.4f\ncy_px %12.4f +- %.4f\n", c.fx_px,
              s.fx_px, c.fy_px, s.fy_px, c.cx_px, s.cx_px, c.cy_px, s.cy_px);
  const char* names[5] = {"k1", "k2", "p1", "p2", "k3"};
  for (std::size_t k = 0; k < 5; ++k) {
    std::printf("%-5s %12.6g +- %.3g%s\n", names[k], c.distortion[k], s.distortion[k],
                s.distortion[k] == 0.0 ? " (held fixed)" : "");
  }
  std::printf("RMS reprojection error %.4f px over %d images; board normals spread over %.1f deg\nwrote %s\n",
              result.rms_reprojection_px, result.used_images, Deg(result.tilt_spread_rad), out_path.c_str());
}

int RunCalibrate(const CalibrateArguments& arguments) {
  CheckArguments(arguments);
  const Checkerboard board = ParseBoard(arguments.board);
  const bool sensor_is_default = arguments.sensor_path.empty();
  const CameraModel sensor_file = Sensor(arguments);
  cv::Size image_size;
  const std::vector<CalibrationImage> images = DetectAll(arguments, board, &image_size);
  const CameraModel sensor = SensorFor(arguments, sensor_file, image_size);
  CameraCalibrationOptions options;
  options.min_images = arguments.min_images;
  options.radial_terms = arguments.radial_terms;
  options.estimate_tangential = !arguments.no_tangential;
  const CameraCalibrationResult result = CalibrateCamera(images, board, sensor, options);
  if (result.ok) {
    const std::string date = arguments.date.empty() ? Today() : arguments.date;
    WriteCameraFile(arguments.out_path, result.camera, FileComment(arguments, board, result, date, sensor_is_default),
                    CalibrationRecord(result, date));
    if (sensor_is_default) {
      std::fprintf(stderr, "%s: note: %s has rmc-camcal's default exposure and sensor noise (--sensor-from)\n",
                   kProgram, arguments.out_path.c_str());
    }
  }
  if (arguments.json) {
    const nlohmann::json j = CalibrationJson(result, board, arguments.out_path);
    cli::RequireFinite(j, kProgram);
    std::cout << j.dump(2) << "\n";
  } else {
    PrintCalibration(result, arguments.out_path);
  }
  if (!result.ok) {
    std::fprintf(stderr, "%s: no calibration: %s\n", kProgram, result.message.c_str());
    return cli::kExitFailure;
  }
  return 0;
}

// ---------------------------------------------------------------------------------------------------------------
// Rendering.

struct RenderArguments {
  BoardArguments board;
  std::string camera_path;
  std::string out_dir;
  int poses = CalibrationPoseOptions{}.count;
  double fill = CalibrationPoseOptions{}.fill;
  double min_tilt_deg = 15.0;
  double max_tilt_deg = 35.0;
  double noise_grey = CheckerboardImageOptions{}.noise_sigma_grey;
  double blur_px = CheckerboardImageOptions{}.blur_sigma_px;
  bool shot_noise = false;
  std::uint64_t seed = 1;
  bool json = false;
};

nlohmann::json PoseJson(const BoardPose& pose) {
  nlohmann::json rotation = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) rotation.push_back({pose.rotation(r, 0), pose.rotation(r, 1), pose.rotation(r, 2)});
  return {{"rotation", rotation},
          {"translation_m", {pose.translation_m.x(), pose.translation_m.y(), pose.translation_m.z()}},
          {"tilt_deg", Deg(std::acos(std::clamp(std::abs(pose.rotation(2, 2)), 0.0, 1.0)))}};
}

CheckerboardImageOptions ImageOptions(const RenderArguments& arguments) {
  CheckerboardImageOptions options;
  options.noise_sigma_grey = arguments.noise_grey;
  options.blur_sigma_px = arguments.blur_px;
  options.shot_noise = arguments.shot_noise;
  if (const std::optional<std::string> problem = CheckerboardImageOptionsProblem(options)) {
    throw BadInput("--noise-grey, --blur-px: " + *problem);
  }
  return options;
}

std::vector<BoardPose> Poses(const RenderArguments& arguments, const CameraModel& camera, const Checkerboard& board) {
  CalibrationPoseOptions options;
  options.count = arguments.poses;
  options.fill = arguments.fill;
  options.min_tilt_rad = arguments.min_tilt_deg / 180.0 * kPi;
  options.max_tilt_rad = arguments.max_tilt_deg / 180.0 * kPi;
  options.seed = arguments.seed;
  try {
    return CalibrationPoses(camera, board, options);
  } catch (const std::invalid_argument& error) {
    throw BadInput(error.what());
  }
}

int RunRender(const RenderArguments& arguments) {
  const CameraModel camera = ReadCameraArgument(arguments.camera_path).camera;
  const Checkerboard board = ParseBoard(arguments.board);
  CheckerboardImageOptions options = ImageOptions(arguments);
  const std::vector<BoardPose> poses = Poses(arguments, camera, board);
  std::error_code made;
  fs::create_directories(arguments.out_dir, made);
  if (made || !fs::is_directory(arguments.out_dir)) {
    throw BadInput("--out-dir: cannot make the folder '" + arguments.out_dir + "'" +
                   (made ? ": " + made.message() : ""));
  }
  const CheckerboardRenderer renderer(camera);
  nlohmann::json truth;
  truth["camera"] = arguments.camera_path;
  truth["board"] = {{"squares", {board.squares_x, board.squares_y}},
                    {"square_mm", board.square_m * 1000.0},
                    {"margin_mm", board.margin_m * 1000.0}};
  truth["noise_sigma_grey"] = options.noise_sigma_grey;
  truth["blur_sigma_px"] = options.blur_sigma_px;
  truth["shot_noise"] = options.shot_noise;
  truth["images"] = nlohmann::json::array();
  std::vector<fs::path> written;
  try {
    for (std::size_t k = 0; k < poses.size(); ++k) {
      char name[64];
      std::snprintf(name, sizeof name, "checkerboard_%02zu.png", k + 1);
      const fs::path path = fs::path(arguments.out_dir) / name;
      // Each image its own noise, all of them reproducible from --seed.
      options.seed = arguments.seed * 1000003u + k;
      SaveImageAtomically(renderer.Render(board, poses[k], options), path.string());
      written.push_back(path);
      std::fprintf(stderr, "%s: [%zu/%zu] %s\n", kProgram, k + 1, poses.size(), path.c_str());
      nlohmann::json image = {{"file", name}, {"pose", PoseJson(poses[k])}, {"corners_px", nlohmann::json::array()}};
      for (const Eigen::Vector2d& corner : CheckerboardCornerPixels(camera, board, poses[k])) {
        image["corners_px"].push_back({corner.x(), corner.y()});
      }
      truth["images"].push_back(image);
    }
    const fs::path truth_path = fs::path(arguments.out_dir) / "truth.json";
    SaveTextAtomically(truth.dump(2) + "\n", truth_path.string(), "truth file");
    written.push_back(truth_path);
  } catch (const std::exception&) {
    // A set without its truth, or a truth without its images, is never left behind.
    for (const fs::path& path : written) std::remove(path.c_str());
    throw;
  }
  if (arguments.json) {
    std::cout << nlohmann::json({{"out_dir", arguments.out_dir},
                                 {"images", poses.size()},
                                 {"truth", (fs::path(arguments.out_dir) / "truth.json").string()}})
                     .dump(2)
              << "\n";
  } else {
    std::printf("wrote %zu images of %s and truth.json to %s\n", poses.size(), camera.name.c_str(),
                arguments.out_dir.c_str());
  }
  return 0;
}

int Main(int argc, char** argv) {
  cli::RouteLibraryLogs(kProgram);  // before any library can log
  CLI::App app{"rmc-camcal: calibrates a camera from checkerboard images and writes its camera file "
               "(docs/vision.md, \"Camera calibration\"). Exit codes: 0 done, 1 no calibration, 2 bad input."};
  CalibrateArguments calibrate;
  AddBoardOptions(app, &calibrate.board);
  app.add_option("images", calibrate.images, "checkerboard images (8-bit grey or colour), the whole board in each");
  app.add_option("--out", calibrate.out_path, "camera file to write (rmc-camera/1)");
  app.add_option("--pixel-pitch-um", calibrate.pixel_pitch_um, "pixel pitch of the sensor, um");
  app.add_option("--sensor-from", calibrate.sensor_path,
                 "camera file whose name, pixel pitch, exposure and sensor noise the new file keeps");
  app.add_option("--name", calibrate.name, "name of the camera in the file");
  app.add_option("--date", calibrate.date, "date of the calibration, YYYY-MM-DD (default: today, UTC)");
  app.add_option("--min-images", calibrate.min_images, "fewer views of the board are refused")->capture_default_str();
  app.add_option("--radial-terms", calibrate.radial_terms, "radial distortion terms estimated: 1 (k1), 2 (k1 k2), "
                 "3 (k1 k2 k3); the others are held at 0")
      ->check(CLI::Range(1, 3))
      ->capture_default_str();
  app.add_flag("--no-tangential", calibrate.no_tangential, "hold p1 and p2 at 0");
  app.add_flag("--json", calibrate.json, "JSON report on stdout");

  RenderArguments render;
  CLI::App* render_command =
      app.add_subcommand("render", "write synthetic checkerboard images of a camera file and their truth.json");
  AddBoardOptions(*render_command, &render.board);
  render_command->add_option("--margin-mm", render.board.margin_mm, "light margin around the squares, mm "
                                                                    "(default: one square)");
  render_command->add_option("--camera", render.camera_path, "camera file (rmc-camera/1)")->required();
  render_command->add_option("--out-dir", render.out_dir, "folder for the images and truth.json")->required();
  render_command->add_option("--poses", render.poses, "number of images")->capture_default_str();
  render_command->add_option("--fill", render.fill, "fraction of the image the board spans face-on")
      ->capture_default_str();
  render_command->add_option("--min-tilt-deg", render.min_tilt_deg, "smallest tilt of the board")
      ->capture_default_str();
  render_command->add_option("--max-tilt-deg", render.max_tilt_deg, "largest tilt of the board")->capture_default_str();
  render_command->add_option("--noise-grey", render.noise_grey, "Gaussian noise, grey levels")->capture_default_str();
  render_command->add_option("--blur-px", render.blur_px, "Gaussian blur sigma, px")->capture_default_str();
  render_command->add_flag("--shot-noise", render.shot_noise, "add photon shot noise from the camera's full well");
  render_command->add_option("--seed", render.seed, "seed of the poses and the noise")->capture_default_str();
  render_command->add_flag("--json", render.json, "JSON summary on stdout");

  if (const std::optional<int> exit_code = cli::Parse(app, kProgram, argc, argv)) return *exit_code;
  if (render_command->parsed()) return cli::RunReporting(kProgram, [&] { return RunRender(render); });
  return cli::RunReporting(kProgram, [&] {
    if (calibrate.out_path.empty()) throw BadInput("--out is required (the camera file to write)");
    if (calibrate.images.empty()) throw BadInput("give the checkerboard images to calibrate from");
    return RunCalibrate(calibrate);
  });
}

}  // namespace
}  // namespace rmc::vision

int main(int argc, char** argv) { return rmc::vision::Main(argc, argv); }
