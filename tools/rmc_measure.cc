// rmc-measure: measures camera images of the ruler (vision/include/rmc/vision/ruler_measurement.h): which graduation
// is nearest the image centre, the offsets along the ruler and from its straight edge, the in-plane rotation, and a
// quality; as a table or JSON, and optionally an annotated image of what was tracked (docs/vision.md,
// "Measurement"). The images are one sequence (each tracked from the one before) unless --independent.
// Exit codes: 0 every image measured, 1 some image could not be measured (or an output not written), 2 bad input.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "cli_common.h"
#include "finite_output.h"
#include "library_logs.h"
#include "vision_inputs.h"
#include "rmc/vision/camera_file.h"
#include "rmc/vision/image_files.h"
#include "rmc/vision/output_files.h"
#include "rmc/vision/ruler_measurement.h"
#include "rmc/vision/vision_files.h"

namespace rmc {
namespace {

using cli::BadInput;
using vision::MeasuredLine;
using vision::RulerMeasurement;

struct Options {
  std::string camera_path;
  std::string ruler_path;
  std::vector<std::string> images;
  std::optional<double> distance_mm;
  std::optional<double> expect_x_mm;
  std::optional<double> step_mm;
  bool independent = false;
  std::string annotate;
  bool json = false;
};

// The image as the camera gives it, 8-bit grey of the camera's size; BadInput naming the file otherwise (a truncated
// or corrupt file too, which OpenCV alone would half decode: image_files.h).
cv::Mat ReadImage(const std::string& path, const vision::CameraModel& camera) {
  cv::Mat image;
  try {
    image = vision::ReadImageFile(path);
  } catch (const vision::ImageFileError& e) {
    throw BadInput(e.what());
  }
  if (image.depth() != CV_8U) {
    throw BadInput(path + ": " + std::to_string(8 * image.elemSize1()) +
                   "-bit pixels; the camera gives 8-bit grey levels");
  }
  if (image.channels() != 1) {
    throw BadInput(path + ": " + std::to_string(image.channels()) + " channels; the camera gives one (grey)");
  }
  if (image.cols != camera.width_px || image.rows != camera.height_px) {
    throw BadInput(path + ": " + std::to_string(image.cols) + " x " + std::to_string(image.rows) + " px, but camera '" +
                   camera.name + "' is " + std::to_string(camera.width_px) + " x " + std::to_string(camera.height_px));
  }
  return image;
}

nlohmann::json Number(double value) { return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr); }

nlohmann::json FrameJson(const std::string& image, const RulerMeasurement& m) {
  nlohmann::json j;
  j["image"] = image;
  j["status"] = vision::StatusName(m.status);
  j["reason"] = m.reason;
  j["tracked"] = m.tracked;
  if (m.ok()) {
    j["graduation"] = m.graduation;
    j["graduation_period"] = m.graduation_period;
    j["kind"] = m.kind ? nlohmann::json(vision::KindName(*m.kind)) : nlohmann::json(nullptr);
    j["index_note"] = m.index_note;
  } else {
    j["graduation"] = nullptr;
  }
  j["along_px"] = Number(m.along_px);
  j["edge_px"] = Number(m.edge_px);
  j["rotation_rad"] = Number(m.rotation_rad);
  j["along_m"] = Number(m.along_m);
  j["edge_m"] = Number(m.edge_m);
  j["distance_m"] = Number(m.distance_m);
  j["distance_from_pitch"] = m.distance_from_pitch;
  j["pitch_px"] = Number(m.pitch_px);
  if (m.ok()) {
    const vision::MeasurementQuality& q = m.quality;
    j["quality"] = {{"residual_rms_grey", q.residual_rms_grey}, {"blur_sigma_px", q.blur_sigma_px},
                    {"contrast_grey", q.contrast_grey},         {"sites", q.sites},
                    {"samples", q.samples},                     {"along_sigma_px", q.along_sigma_px},
                    {"edge_sigma_px", q.edge_sigma_px},         {"rotation_sigma_rad", q.rotation_sigma_rad},
                    {"score", q.score}};
  }
  return j;
}

std::string GraduationText(const RulerMeasurement& m) {
  if (!m.ok()) return "-";
  std::string text = std::to_string(m.graduation);
  if (m.graduation_period > 0) text += " mod " + std::to_string(m.graduation_period);
  return text;
}

void PrintHeader() {
  std::printf("%-5s %-19s %9s %10s %10s %10s %11s %9s %8s %8s  %s\n", "frame", "status", "grad", "along_px",
              "along_um", "edge_px", "edge_um", "rot_mrad", "sigma_px", "rms_grey", "image / reason");
}

void PrintRow(std::size_t frame, const std::string& image, const RulerMeasurement& m) {
  if (!m.ok()) {
    std::printf("%-5zu %-19s %9s %10s %10s %10s %11s %9s %8s %8s  %s: %s\n", frame, vision::StatusName(m.status), "-",
                "-", "-", "-", "-", "-", "-", "-", image.c_str(), m.reason.c_str());
    return;
  }
  std::printf("%-5zu %-19s %9s %+10.4f %+10.3f %+10.4f %+11.3f %+9.4f %8.4f %8.2f  %s\n", frame,
              vision::StatusName(m.status), GraduationText(m).c_str(), m.along_px, 1e6 * m.along_m, m.edge_px,
              1e6 * m.edge_m, 1e3 * m.rotation_rad, m.quality.along_sigma_px, m.quality.residual_rms_grey,
              image.c_str());
}

// ---- annotation -------------------------------------------------------------------------------------------------

// Lines drawn with 4 bits of sub-pixel position, so that a fitted line falls where it was found.
void Line(cv::Mat* canvas, const Eigen::Vector2d& a, const Eigen::Vector2d& b, const cv::Scalar& colour) {
  constexpr int kShift = 4;
  auto fixed_point = [](const Eigen::Vector2d& p) {
    constexpr double kScale = 1 << kShift;
    return cv::Point(static_cast<int>(std::lround(p.x() * kScale)), static_cast<int>(std::lround(p.y() * kScale)));
  };
  cv::line(*canvas, fixed_point(a), fixed_point(b), colour, 1, cv::LINE_AA, kShift);
}

void Cross(cv::Mat* canvas, const Eigen::Vector2d& p, double half, const cv::Scalar& colour) {
  Line(canvas, p - Eigen::Vector2d(half, 0.0), p + Eigen::Vector2d(half, 0.0), colour);
  Line(canvas, p - Eigen::Vector2d(0.0, half), p + Eigen::Vector2d(0.0, half), colour);
}

void Text(cv::Mat* canvas, const std::string& text, const cv::Point& at, const cv::Scalar& colour, double size = 0.6) {
  cv::putText(*canvas, text, at, cv::FONT_HERSHEY_SIMPLEX, size, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(*canvas, text, at, cv::FONT_HERSHEY_SIMPLEX, size, colour, 1, cv::LINE_AA);
}

// BGR colours.
const cv::Scalar kGreen(60, 220, 60), kCyan(230, 200, 0), kRed(40, 40, 240), kYellow(0, 230, 255),
    kMagenta(230, 60, 230), kWhite(255, 255, 255);

cv::Mat Annotated(const cv::Mat& image, const RulerMeasurement& m, const vision::CameraModel& camera) {
  cv::Mat canvas;
  cv::cvtColor(image, canvas, cv::COLOR_GRAY2BGR);
  for (const MeasuredLine& line : m.lines) {
    const cv::Scalar colour = line.role == MeasuredLine::Role::kStraightEdge ? kGreen
                              : line.role == MeasuredLine::Role::kCentre     ? kRed
                                                                             : kCyan;
    Line(&canvas, line.begin_px, line.end_px, colour);
    for (const Eigen::Vector2d& site : line.sites_px) Cross(&canvas, site, 2.0, kYellow);
  }
  for (const vision::SeenGraduation& g : m.graduations) {
    std::string label = std::to_string(g.graduation);
    if (g.kind == vision::GraduationKind::kMajor) label += " M";
    if (g.kind == vision::GraduationKind::kMid) label += " m";
    const bool nearest = g.graduation == m.graduation;
    Text(&canvas, label, cv::Point(static_cast<int>(g.centre_px.x()) - 8, static_cast<int>(g.centre_px.y())),
         nearest ? kRed : kWhite, nearest ? 0.7 : 0.5);
  }
  Cross(&canvas, Eigen::Vector2d(camera.cx_px, camera.cy_px), 12.0, kMagenta);
  char summary[256];
  if (m.ok()) {
    std::snprintf(summary, sizeof summary, "graduation %s  along %+.4f px  edge %+.4f px  rotation %+.3f mrad",
                  GraduationText(m).c_str(), m.along_px, m.edge_px, 1e3 * m.rotation_rad);
    Text(&canvas, summary, cv::Point(10, 25), kGreen);
  } else {
    std::snprintf(summary, sizeof summary, "%s: %s", vision::StatusName(m.status), m.reason.c_str());
    Text(&canvas, summary, cv::Point(10, 25), kRed, 0.5);
  }
  return canvas;
}

// Where the annotation of `image` goes: --annotate itself for a single image that is not a directory, else a
// file in the --annotate directory named after the image.
std::string AnnotationPath(const Options& o, const std::string& image) {
  if (o.images.size() == 1 && !std::filesystem::is_directory(o.annotate)) return o.annotate;
  return (std::filesystem::path(o.annotate) / (std::filesystem::path(image).stem().string() + ".annotated.png"))
      .string();
}

void CheckAnnotate(const Options& o) {
  if (o.annotate.empty()) return;
  std::vector<cli::NamedPath> inputs = {{"--camera", o.camera_path}, {"--ruler", o.ruler_path}};
  for (const std::string& image : o.images) inputs.push_back({"the input image", image});
  for (const std::string& image : o.images) cli::RequireOutputsApart(inputs, {{"--annotate", AnnotationPath(o, image)}});
  if (std::filesystem::is_directory(o.annotate)) return;
  if (o.images.size() > 1) {
    throw BadInput("--annotate '" + o.annotate + "': with several images it must be an existing directory");
  }
  if (!vision::CanWriteImage(o.annotate)) {
    throw BadInput("--annotate '" + o.annotate + "': the extension names no image format that can be written (.png)");
  }
}

int Run(const Options& o) {
  CheckAnnotate(o);
  if (o.distance_mm && !(std::isfinite(*o.distance_mm) && *o.distance_mm > 0.0)) {
    throw BadInput("--distance-mm: must be positive");
  }
  if (o.expect_x_mm && !std::isfinite(*o.expect_x_mm)) throw BadInput("--expect-x-mm: must be finite");
  if (o.step_mm && !std::isfinite(*o.step_mm)) throw BadInput("--step-mm: must be finite");
  const cli::RulerAndCamera inputs = cli::LoadRulerAndCamera(o.ruler_path, o.camera_path);
  const vision::RulerSpec& ruler = inputs.ruler;
  const vision::CameraModel& camera = inputs.camera;
  // Every image is checked before any is measured: bad input stops the run before it prints half a result.
  for (const std::string& path : o.images) ReadImage(path, camera);

  vision::RulerMeasurer measurer(ruler, camera);
  nlohmann::json frames = nlohmann::json::array();
  if (!o.json) PrintHeader();
  bool all_measured = true;
  bool all_written = true;
  for (std::size_t i = 0; i < o.images.size(); ++i) {
    const cv::Mat image = ReadImage(o.images[i], camera);
    vision::MeasurementPrior prior;
    if (o.distance_mm) prior.distance_m = *o.distance_mm / 1000.0;
    if (i == 0 || o.independent) {
      if (o.expect_x_mm) prior.axis_x_m = (*o.expect_x_mm + (o.independent && o.step_mm ? i * *o.step_mm : 0.0)) / 1e3;
    } else if (o.step_mm) {
      prior.step_x_m = *o.step_mm / 1000.0;
    }
    if (o.independent) measurer.Reset();
    const RulerMeasurement m = measurer.Measure(image, prior);
    all_measured = all_measured && m.ok();
    if (o.json) {
      frames.push_back(FrameJson(o.images[i], m));
    } else {
      PrintRow(i, o.images[i], m);
    }
    if (!o.annotate.empty()) {
      try {
        vision::SaveImageAtomically(Annotated(image, m, camera), AnnotationPath(o, o.images[i]));
      } catch (const std::exception& e) {
        std::cerr << "rmc-measure: " << e.what() << "\n";
        all_written = false;
      }
    }
  }
  if (o.json) {
    nlohmann::json j;
    j["schema"] = "rmc-measure/1";
    j["camera"] = {{"file", o.camera_path}, {"name", camera.name}};
    j["ruler"] = {{"file", o.ruler_path}, {"name", ruler.name}, {"pitch_m", ruler.pitch_m}};
    j["frames"] = frames;
    cli::RequireFinite(j, "rmc-measure");
    std::cout << j.dump(2) << "\n";
  }
  return all_measured && all_written ? 0 : cli::kExitFailure;
}

int Main(int argc, char** argv) {
  cli::RouteLibraryLogs("rmc-measure");  // before any library can log
  CLI::App app{"rmc-measure: measures camera images of the ruler: the graduation nearest the image centre, the "
               "offsets along the ruler and from its straight edge, the rotation (docs/vision.md, \"Measurement\"). "
               "Exit codes: 0 every image measured, 1 some could not be, 2 bad input."};
  Options o;
  app.add_option("--camera", o.camera_path, "camera file (config/cameras/*.yaml)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--ruler", o.ruler_path, "ruler file (config/rulers/*.yaml)")->required()->check(CLI::ExistingFile);
  app.add_option("--distance-mm", o.distance_mm,
                 "the displacement sensor's distance t along the axis, mm; without it the scale comes from the "
                 "measured pitch");
  app.add_option("--expect-x-mm", o.expect_x_mm,
                 "where the first image's axis is expected along the ruler (c_x, mm), for an absolute graduation "
                 "index; without it the index is given modulo the mark period");
  app.add_option("--step-mm", o.step_mm, "commanded step along the ruler between consecutive images, mm");
  app.add_flag("--independent", o.independent, "measure every image afresh instead of tracking from the one before");
  app.add_option("--annotate", o.annotate,
                 "draw what was tracked: an image file (.png) for one image, an existing directory for several");
  app.add_flag("--json", o.json, "JSON on stdout instead of the table");
  app.add_option("images", o.images, "IMAGE...: 8-bit grey images of the camera's size")->required();
  if (const std::optional<int> exit_code = cli::Parse(app, "rmc-measure", argc, argv)) return *exit_code;
  return cli::RunReporting("rmc-measure", [&] { return Run(o); });
}

}  // namespace
}  // namespace rmc

int main(int argc, char** argv) { return rmc::Main(argc, argv); }
