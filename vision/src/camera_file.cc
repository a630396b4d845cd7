#include "rmc/vision/camera_file.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "text_files.h"
#include "yaml_fields.h"

namespace rmc::vision {

namespace {

// The strict YAML reading and the atomic writing of the core's file formats (core/src/yaml_fields.h).
using namespace yaml_fields;
using text_files::FormatNumber;

constexpr FileKind kCameraFile = {"rmc-camera/1", "a camera file", "a camera file", "schema, name, width_px, ..."};
// Far more than any camera file; it stops a mistaken path such as /dev/zero from reading forever.
constexpr std::size_t kMaxFileBytes = 1u << 20;
// Larger than any sensor rmc will meet, small enough that width * height stays far inside an int.
constexpr int kMaxImageSidePx = 1 << 16;

constexpr const char* kDistortionKeys[5] = {"k1", "k2", "p1", "p2", "k3"};

// Division by an exact power of ten, like the core's MmToM: the quotient is correctly rounded, so that the
// writer can find the text that reads back as exactly the SI value (ExactText).
double UmToM(double um) { return um / 1e6; }
double MToUm(double m) { return m * 1e6; }
double MsToS(double ms) { return ms / 1000.0; }
double SToMs(double s) { return s * 1000.0; }

// A quantity the writer gives in its first unit when that is exact, else in SI (the second unit).
struct WrittenQuantity {
  Quantity quantity;
  double (*from_si)(double);
};
constexpr WrittenQuantity kPixelPitch = {{{{"um", UmToM}, {"m", Identity}}}, MToUm};
constexpr WrittenQuantity kDuration = {{{{"ms", MsToS}, {"s", Identity}}}, SToMs};

// ---------------------------------------------------------------------------------------------------------------
// Reading.

// Where each field of the model came from, so that the model's own check (CameraProblem, which names the field:
// "fx_px: must be positive ...") can point at the line and the key of the file.
struct FieldPlace {
  int line;
  std::string key;   // as the file spells it: pixel_pitch_um, distortion.k1
  std::string text;  // the value as the file writes it, in the file's unit
};
using FieldPlaces = std::map<std::string, FieldPlace>;

// places: where to note the value's place, under `field`, the model's name for it ("": the key itself).
double RequiredNumber(const MapReader& map, const std::string& key, FieldPlaces* places = nullptr,
                      const std::string& field = "") {
  const MapReader::Entry& entry = Required(map, key, "");
  if (places != nullptr) {
    (*places)[field.empty() ? key : field] = {LineOf(entry.value, entry.line), map.PathOf(key), Describe(entry.value)};
  }
  return ReadNumber(map, key, entry.value, entry.line);
}

double RequiredWithUnit(const MapReader& map, const std::string& base, const WrittenQuantity& written,
                        const std::string& field, FieldPlaces* places) {
  const UnitEntry found = RequiredEntry(map, base, written.quantity);
  (*places)[field] = {LineOf(found.entry->value, found.entry->line), map.PathOf(found.entry->key),
                      Describe(found.entry->value)};
  return ReadUnitValue(map, found);
}

int RequiredWholeNumber(const MapReader& map, const std::string& key, int min, int max, const std::string& what,
                        FieldPlaces* places = nullptr) {
  const double value = RequiredNumber(map, key, places);
  if (!(value == std::floor(value) && value >= min && value <= max)) {
    const MapReader::Entry& entry = *map.Find(key);
    map.Fail(entry, "must be a whole number of " + what + " from " + std::to_string(min) + " to " +
                        std::to_string(max) + ", got " + Describe(entry.value));
  }
  return static_cast<int>(value);
}

std::vector<std::string> FileKeys() {
  std::vector<std::string> keys = {"schema", "name", "width_px", "height_px", "fx_px", "fy_px", "cx_px", "cy_px",
                                   "distortion", "full_well_electrons", "read_noise_grey", "black_level_grey",
                                   "calibration"};
  AddSpellings("pixel_pitch", kPixelPitch.quantity, &keys);
  AddSpellings("exposure", kDuration.quantity, &keys);
  return keys;
}

std::array<double, 5> ReadDistortion(const MapReader& file, FieldPlaces* places) {
  const MapReader::Entry& entry = Required(file, "distortion", "give {k1, k2, p1, p2, k3} (OpenCV's model)");
  const MapReader map(file.source(), "distortion", entry.value, entry.line);
  map.ExpectOnly({kDistortionKeys, kDistortionKeys + 5});
  std::array<double, 5> distortion{};
  for (std::size_t i = 0; i < 5; ++i) {
    distortion[i] = RequiredNumber(map, kDistortionKeys[i], places, std::string("distortion.") + kDistortionKeys[i]);
  }
  return distortion;
}

double NonNegative(const MapReader& map, const std::string& key) {
  const double value = RequiredNumber(map, key);
  if (value < 0.0) map.Fail(*map.Find(key), "must not be negative, got " + Describe(map.Find(key)->value));
  return value;
}

CameraIntrinsicSigmas ReadSigmas(const MapReader& record) {
  const MapReader::Entry& entry =
      Required(record, "standard_deviations", "give one standard deviation per intrinsic (0 when held fixed)");
  const MapReader map(record.source(), record.PathOf("standard_deviations"), entry.value, entry.line);
  std::vector<std::string> keys = {"fx_px", "fy_px", "cx_px", "cy_px"};
  keys.insert(keys.end(), kDistortionKeys, kDistortionKeys + 5);
  map.ExpectOnly(keys);
  CameraIntrinsicSigmas sigma;
  sigma.fx_px = NonNegative(map, "fx_px");
  sigma.fy_px = NonNegative(map, "fy_px");
  sigma.cx_px = NonNegative(map, "cx_px");
  sigma.cy_px = NonNegative(map, "cy_px");
  for (std::size_t i = 0; i < 5; ++i) sigma.distortion[i] = NonNegative(map, kDistortionKeys[i]);
  return sigma;
}

std::optional<CameraCalibrationRecord> ReadCalibration(const MapReader& file) {
  const MapReader::Entry* entry = file.Find("calibration");
  if (entry == nullptr) return std::nullopt;
  const MapReader map(file.source(), "calibration", entry->value, entry->line);
  map.ExpectOnly({"rms_reprojection_px", "images", "date", "standard_deviations"});
  CameraCalibrationRecord record;
  record.rms_reprojection_px = NonNegative(map, "rms_reprojection_px");
  record.images = RequiredWholeNumber(map, "images", 1, 1000000, "images");
  record.date = ReadNonEmptyString(map, Required(map, "date", "the day of the calibration, 2026-12-12"));
  record.sigma = ReadSigmas(map);
  return record;
}

// The model's own check (CameraProblem) has the last word. Its message, "FIELD: problem, got VALUE", starts with
// the model's field, which names the line and the key; the value is restated as the file writes it (10 in
// pixel_pitch_um rather than the 1e-05 m of the model).
[[noreturn]] void FailAtField(const MapReader& file, const FieldPlaces& places, const std::string& problem) {
  const std::size_t colon = problem.find(": ");
  const auto place = places.find(colon == std::string::npos ? "" : problem.substr(0, colon));
  if (place == places.end()) file.Fail(file.line(), "(camera)", problem);
  const std::size_t got = problem.rfind(", got ");
  const std::string what = problem.substr(colon + 2, got == std::string::npos ? std::string::npos : got - colon - 2);
  file.Fail(place->second.line, place->second.key, what + ", got " + place->second.text);
}

CameraFile ReadCamera(const std::string& source, const YAML::Node& root) {
  const MapReader file(source, root, kCameraFile);
  // The schema first: a file of another schema is better told so than listed its unknown keys.
  ReadSchema(file, kCameraFile);
  file.ExpectOnly(FileKeys());
  FieldPlaces places;
  CameraFile out;
  CameraModel& camera = out.camera;
  camera.name = ReadNonEmptyString(file, Required(file, "name", ""));
  camera.width_px = RequiredWholeNumber(file, "width_px", 1, kMaxImageSidePx, "pixels", &places);
  camera.height_px = RequiredWholeNumber(file, "height_px", 1, kMaxImageSidePx, "pixels", &places);
  camera.pixel_pitch_m = RequiredWithUnit(file, "pixel_pitch", kPixelPitch, "pixel_pitch_m", &places);
  camera.fx_px = RequiredNumber(file, "fx_px", &places);
  camera.fy_px = RequiredNumber(file, "fy_px", &places);
  camera.cx_px = RequiredNumber(file, "cx_px", &places);
  camera.cy_px = RequiredNumber(file, "cy_px", &places);
  camera.distortion = ReadDistortion(file, &places);
  camera.exposure_s = RequiredWithUnit(file, "exposure", kDuration, "exposure_s", &places);
  camera.full_well_electrons = RequiredNumber(file, "full_well_electrons", &places);
  camera.read_noise_grey = RequiredNumber(file, "read_noise_grey", &places);
  camera.black_level_grey = RequiredNumber(file, "black_level_grey", &places);
  out.calibration = ReadCalibration(file);
  if (const std::optional<std::string> problem = CameraProblem(camera)) FailAtField(file, places, *problem);
  return out;
}

// ---------------------------------------------------------------------------------------------------------------
// Writing.

bool SameBits(double a, double b) {
  std::uint64_t x = 0;
  std::uint64_t y = 0;
  std::memcpy(&x, &a, sizeof x);
  std::memcpy(&y, &b, sizeof y);
  return x == y;
}

// The shortest text of `si` in the first unit of `written` that reads back as exactly `si`, if there is one. The
// value we want can sit an ulp or two either side of the first guess; the guess comes first so that it wins ties.
std::optional<std::string> ExactText(double si, const WrittenQuantity& written) {
  const Unit& unit = written.quantity.units[0];
  const double guess = written.from_si(si);
  const double up = std::nextafter(guess, HUGE_VAL);
  const double down = std::nextafter(guess, -HUGE_VAL);
  const double candidates[] = {guess, up, down, std::nextafter(up, HUGE_VAL), std::nextafter(down, -HUGE_VAL)};
  std::optional<std::string> best;
  for (double candidate : candidates) {
    if (!std::isfinite(candidate) || !SameBits(unit.to_si(candidate), si)) continue;
    std::string text = FormatNumber(candidate);
    if (!best || text.size() < best->size()) best = std::move(text);
  }
  return best;
}

void EmitNumber(YAML::Emitter& out, const std::string& key, double value) {
  out << YAML::Key << key << YAML::Value << FormatNumber(value);
}

// In the unit a person reads (um, ms) when that text is exact, else in SI; both read back bit for bit.
void EmitWithUnit(YAML::Emitter& out, const std::string& base, double si, const WrittenQuantity& written) {
  if (const std::optional<std::string> text = ExactText(si, written)) {
    out << YAML::Key << base + "_" + written.quantity.units[0].suffix << YAML::Value << *text;
  } else {
    EmitNumber(out, base + "_" + written.quantity.units[1].suffix, si);
  }
}

void EmitIntrinsicsMap(YAML::Emitter& out, const std::string& key, const std::array<double, 5>& values,
                       const std::vector<std::pair<std::string, double>>& leading) {
  out << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginMap;
  for (const auto& [name, value] : leading) EmitNumber(out, name, value);
  for (std::size_t i = 0; i < 5; ++i) EmitNumber(out, kDistortionKeys[i], values[i]);
  out << YAML::EndMap;
}

std::string CommentLines(const std::string& comment) {
  std::string lines;
  std::istringstream in(comment);
  std::string line;
  while (std::getline(in, line)) lines += line.empty() ? "#\n" : "# " + line + "\n";
  return lines;
}

std::string EmitCamera(const CameraFile& file) {
  const CameraModel& camera = file.camera;
  YAML::Emitter out;
  out.SetIndent(2);
  out << YAML::BeginMap;
  out << YAML::Key << "schema" << YAML::Value << kCameraFile.schema;
  out << YAML::Key << "name" << YAML::Value << camera.name;
  out << YAML::Key << "width_px" << YAML::Value << std::to_string(camera.width_px);
  out << YAML::Key << "height_px" << YAML::Value << std::to_string(camera.height_px);
  EmitWithUnit(out, "pixel_pitch", camera.pixel_pitch_m, kPixelPitch);
  EmitNumber(out, "fx_px", camera.fx_px);
  EmitNumber(out, "fy_px", camera.fy_px);
  EmitNumber(out, "cx_px", camera.cx_px);
  EmitNumber(out, "cy_px", camera.cy_px);
  EmitIntrinsicsMap(out, "distortion", camera.distortion, {});
  EmitWithUnit(out, "exposure", camera.exposure_s, kDuration);
  EmitNumber(out, "full_well_electrons", camera.full_well_electrons);
  EmitNumber(out, "read_noise_grey", camera.read_noise_grey);
  EmitNumber(out, "black_level_grey", camera.black_level_grey);
  if (file.calibration) {
    const CameraCalibrationRecord& record = *file.calibration;
    const CameraIntrinsicSigmas& sigma = record.sigma;
    out << YAML::Key << "calibration" << YAML::Value << YAML::BeginMap;
    EmitNumber(out, "rms_reprojection_px", record.rms_reprojection_px);
    out << YAML::Key << "images" << YAML::Value << std::to_string(record.images);
    out << YAML::Key << "date" << YAML::Value << YAML::DoubleQuoted << record.date;
    EmitIntrinsicsMap(out, "standard_deviations", sigma.distortion,
                      {{"fx_px", sigma.fx_px}, {"fy_px", sigma.fy_px}, {"cx_px", sigma.cx_px}, {"cy_px", sigma.cy_px}});
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
  if (!out.good()) throw std::logic_error("CameraToYaml: yaml-cpp emitter: " + out.GetLastError());
  return std::string(out.c_str()) + "\n";
}

}  // namespace

CameraFile ParseCameraYaml(const std::string& yaml_text, const std::string& source_name) {
  return RethrowAs<CameraFileError>(
      [&] { return ReadCamera(source_name, ParseSingleDocument(yaml_text, source_name, kCameraFile)); });
}

CameraFile ReadCameraFile(const std::string& path) {
  const std::string text = text_files::ReadWholeFileOrThrow<CameraFileError>(path, "camera file", kMaxFileBytes);
  return ParseCameraYaml(text, path);
}

CameraModel LoadCameraFile(const std::string& path) { return ReadCameraFile(path).camera; }

std::string CameraToYaml(const CameraFile& file, const std::string& comment) {
  if (const std::optional<std::string> problem = CameraProblem(file.camera)) {
    throw std::invalid_argument("CameraToYaml: camera '" + file.camera.name + "': " + *problem);
  }
  std::string text = CommentLines(comment) + EmitCamera(file);
  // What the reader alone checks (a name, a sane record): a file that would not load is never written.
  try {
    ParseCameraYaml(text, "(written text)");
  } catch (const CameraFileError& error) {
    throw std::invalid_argument("CameraToYaml: camera '" + file.camera.name + "' would not load again: " +
                                error.what());
  }
  return text;
}

void WriteCameraFile(const std::string& path, const CameraModel& camera, const std::string& comment,
                     const std::optional<CameraCalibrationRecord>& calibration) {
  constexpr char kNoun[] = "camera file";
  std::string text;
  try {
    text = CameraToYaml({camera, calibration}, comment);
  } catch (const std::invalid_argument& error) {
    text_files::FailSave(kNoun, path, error.what());
  }
  text_files::SaveTextAtomically(kNoun, text, path);
}

}  // namespace rmc::vision
