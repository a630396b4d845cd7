// The C500C application shell as rmc speaks it (a465_protocol.h; docs/a465-protocol.md for what is assumed).
#include "rmc/lab/a465_protocol.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>

namespace rmc::lab::a465 {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRadPerDeg = kPi / 180.0;
// Decimals of every number rmc writes, and of every number the emulator prints.
constexpr int kDecimals = 4;

// The marker of a RAPL-3 exception line; the code text follows between single quotes.
constexpr std::string_view kExceptionMarker = "exception raised (code = '";

std::string Lower(std::string_view text) {
  std::string lower(text);
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c); });
  return lower;
}

bool EndsWith(std::string_view text, std::string_view suffix) {
  return text.size() >= suffix.size() && text.substr(text.size() - suffix.size()) == suffix;
}

std::string_view TrimBlanks(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t')) text.remove_suffix(1);
  return text;
}

std::string Line(std::string_view text) { return std::string(text) + std::string(kLineEnd); }
std::string Command(std::string_view text) { return std::string(text) + std::string(kCommandEnd); }

// A strict left-to-right reader of one line: every character must be consumed by the grammar.
class LineCursor {
 public:
  explicit LineCursor(std::string_view line) : rest_(line) {}
  bool Literal(std::string_view text) {
    if (rest_.substr(0, text.size()) != text) return false;
    rest_.remove_prefix(text.size());
    return true;
  }
  void Blanks() {
    while (!rest_.empty() && rest_.front() == ' ') rest_.remove_prefix(1);
  }
  // A wire number up to the next ',', '}' or end.
  std::optional<double> Number() {
    const std::size_t end = rest_.find_first_of(",}");
    const std::optional<double> value = ParseWireNumber(rest_.substr(0, end));
    if (value) rest_.remove_prefix(end == std::string_view::npos ? rest_.size() : end);
    return value;
  }
  bool AtEnd() const { return rest_.empty(); }

 private:
  std::string_view rest_;
};

// "{n, n, ...}" with 6 numbers, or 8 with the two extra axes; blanks allowed after each comma only.
std::optional<std::vector<double>> ReadConstant(LineCursor& cursor) {
  if (!cursor.Literal("{")) return std::nullopt;
  std::vector<double> values;
  while (true) {
    const std::optional<double> value = cursor.Number();
    if (!value) return std::nullopt;
    values.push_back(*value);
    if (cursor.Literal("}")) break;
    if (!cursor.Literal(",")) return std::nullopt;
    cursor.Blanks();
    if (values.size() >= static_cast<std::size_t>(kNumJoints + 2)) return std::nullopt;
  }
  if (values.size() != static_cast<std::size_t>(kNumJoints) &&
      values.size() != static_cast<std::size_t>(kNumJoints + 2)) {
    return std::nullopt;
  }
  return values;
}

// A whole line "<prefix>{...}" (or "<prefix>#{...}" for joints); nullopt when the line is anything else.
std::optional<std::vector<double>> ReadConstantLine(std::string_view line, std::string_view prefix) {
  LineCursor cursor(line);
  if (!cursor.Literal(prefix)) return std::nullopt;
  std::optional<std::vector<double>> values = ReadConstant(cursor);
  if (!values || !cursor.AtEnd()) return std::nullopt;
  return values;
}

WireLocation LocationOf(const std::vector<double>& v) { return WireLocation{v[0], v[1], v[2], v[3], v[4], v[5]}; }

std::string DescribeBody(const Reply& reply) {
  if (reply.body.empty()) return "nothing";
  std::string text = "'" + reply.body.front() + "'";
  if (reply.body.size() > 1) text += " and " + std::to_string(reply.body.size() - 1) + " more line(s)";
  return text;
}

}  // namespace

std::string AshPrompt(const std::string& app) { return app + "> "; }

// ---- Values ----------------------------------------------------------------------------------------------------

JointVector JointConvention::ToModel(const WireJointsDeg& wire) const {
  JointVector model{};
  for (int i = 0; i < kNumJoints; ++i) model[i] = sign[i] * wire[i] * kRadPerDeg + offset_rad[i];
  return model;
}

WireJointsDeg JointConvention::ToWire(const JointVector& model_rad) const {
  WireJointsDeg wire{};
  for (int i = 0; i < kNumJoints; ++i) wire[i] = sign[i] * (model_rad[i] - offset_rad[i]) / kRadPerDeg;
  return wire;
}

double JointConvention::IncrementToWireDeg(int joint_index, double delta_rad) const {
  return sign[joint_index] * delta_rad / kRadPerDeg;
}

std::string JointConvention::Check() const {
  for (int i = 0; i < kNumJoints; ++i) {
    if (sign[i] != 1.0 && sign[i] != -1.0) return "joint " + std::to_string(i + 1) + ": sign must be +1 or -1";
    if (!std::isfinite(offset_rad[i])) return "joint " + std::to_string(i + 1) + ": offset is not finite";
  }
  return "";
}

RigidTransformParameters ToSi(const WireLocation& location) {
  RigidTransformParameters si;
  si.x = location.x_mm * 1e-3;
  si.y = location.y_mm * 1e-3;
  si.z = location.z_mm * 1e-3;
  si.yaw = location.yaw_deg * kRadPerDeg;
  si.pitch = location.pitch_deg * kRadPerDeg;
  si.roll = location.roll_deg * kRadPerDeg;
  return si;
}

WireLocation ToWire(const RigidTransformParameters& location_si) {
  return WireLocation{location_si.x * 1e3,         location_si.y * 1e3,           location_si.z * 1e3,
                      location_si.yaw / kRadPerDeg, location_si.pitch / kRadPerDeg, location_si.roll / kRadPerDeg};
}

// ---- Commands --------------------------------------------------------------------------------------------------

namespace {

// The command of each "where" and the label of its reply lines.
struct WhereText {
  const char* command;
  const char* label;
};

WhereText TextOf(Where where) {
  switch (where) {
    case Where::kCommanded: return {"w0", "Commanded"};
    case Where::kActual: return {"w2", "Actual"};
    case Where::kEndPoint: return {"w4", "End point"};
  }
  return {"w?", "Position"};
}

}  // namespace

const char* WhereName(Where where) { return TextOf(where).command; }

std::optional<std::string> FormatWireNumber(double value) {
  if (!std::isfinite(value) || std::abs(value) >= kMaxWireMagnitude) return std::nullopt;
  // At most "-9999.9999" plus slack; to_chars says when the buffer is too small, and then nothing is written.
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value, std::chars_format::fixed, kDecimals);
  if (result.ec != std::errc()) return std::nullopt;
  std::string text(buffer, result.ptr);
  // 9999.99996 rounds to "10000.0000": past the grammar's four integer digits.
  const std::size_t point = text.find('.');
  if (point == std::string::npos || point - (text[0] == '-' ? 1 : 0) > 4) return std::nullopt;
  if (text[0] == '-' && text.find_first_not_of("-0.") == std::string::npos) text.erase(0, 1);
  return text;
}

std::string WhereCommand(Where where) { return Command(WhereName(where)); }
std::string HereCommand() { return Command("here"); }
std::string StoreHereCommand(const std::string& name) { return Command("here " + name); }

std::optional<std::string> JointCommand(int joint, double delta_deg) {
  const std::optional<std::string> number = FormatWireNumber(delta_deg);
  if (joint < 1 || joint > kNumJoints || !number) return std::nullopt;
  return Command("joint " + std::to_string(joint) + "," + *number);
}

std::optional<std::string> ShiftCommand(const std::string& name, const WireLocation& delta) {
  if (!IsValidVariableName(name)) return std::nullopt;
  const double values[6] = {delta.x_mm, delta.y_mm, delta.z_mm, delta.yaw_deg, delta.pitch_deg, delta.roll_deg};
  std::string text = "wshift " + name;
  for (double value : values) {
    const std::optional<std::string> number = FormatWireNumber(value);
    if (!number) return std::nullopt;
    text += "," + *number;
  }
  return Command(text);
}

std::string MoveCommand(const std::string& name) { return Command("move " + name); }
std::string StraightMoveCommand(const std::string& name) { return Command("moves " + name); }
std::string SpeedQueryCommand() { return Command("speed"); }
std::string SpeedCommand(int percent) { return Command("speed " + std::to_string(percent)); }
std::string ReadyCommand() { return Command("ready"); }
std::string OnlineCommand(bool on) { return Command(on ? "online on" : "online off"); }
std::string VersionCommand() { return Command("robotver"); }
std::string StartAshCommand(const std::string& app) { return Command("ash " + app); }
std::string WakeCommand() { return Command(""); }
std::string HaltCommand() { return Command("halt"); }
std::string AnswerExitQuestion(bool yes) { return Command(yes ? "y" : "n"); }

bool IsValidVariableName(const std::string& name) {
  if (name.empty() || name.size() > 31) return false;
  auto is_letter = [](char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); };
  if (!is_letter(name[0])) return false;
  return std::all_of(name.begin(), name.end(),
                     [&](char c) { return is_letter(c) || (c >= '0' && c <= '9') || c == '_'; });
}

namespace {

// A number exactly as FormatWireNumber writes it: optional '-', 1 to 4 digits, '.', 4 digits.
bool IsWrittenNumber(std::string_view text) {
  if (!text.empty() && text.front() == '-') text.remove_prefix(1);
  const std::size_t point = text.find('.');
  if (point == std::string_view::npos || point < 1 || point > 4 || text.size() != point + 1 + kDecimals) return false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (i != point && (text[i] < '0' || text[i] > '9')) return false;
  }
  return true;
}

bool IsWholeNumberIn(std::string_view text, int low, int high) {
  int value = 0;
  const auto result = std::from_chars(text.data(), text.data() + text.size(), value);
  return !text.empty() && text.front() != '-' && text.front() != '+' && result.ec == std::errc() &&
         result.ptr == text.data() + text.size() && value >= low && value <= high &&
         !(text.size() > 1 && text.front() == '0');
}

// The comma-separated items after "verb " of a command line.
std::vector<std::string_view> Items(std::string_view arguments) {
  std::vector<std::string_view> items;
  while (true) {
    const std::size_t comma = arguments.find(',');
    items.push_back(arguments.substr(0, comma));
    if (comma == std::string_view::npos) break;
    arguments.remove_prefix(comma + 1);
  }
  return items;
}

// Whether `text` (without its line end) is a command of the grammar; why not otherwise.
std::string CommandGrammarProblem(std::string_view text) {
  for (std::string_view bare : {"", "w0", "w2", "w4", "here", "speed", "ready", "robotver", "halt", "y", "n"}) {
    if (text == bare) return "";
  }
  const std::size_t space = text.find(' ');
  if (space == std::string_view::npos) return "unknown command";
  const std::string_view verb = text.substr(0, space);
  const std::string_view arguments = text.substr(space + 1);
  const std::vector<std::string_view> items = Items(arguments);
  if (verb == "here" || verb == "move" || verb == "moves" || verb == "ash") {
    return IsValidVariableName(std::string(arguments)) ? "" : "not a variable name";
  }
  if (verb == "speed") return IsWholeNumberIn(arguments, 1, 100) ? "" : "speed is not a whole number from 1 to 100";
  if (verb == "online") return arguments == "on" || arguments == "off" ? "" : "online takes on or off";
  if (verb == "joint") {
    if (items.size() != 2 || !IsWholeNumberIn(items[0], 1, kNumJoints)) return "joint takes a joint 1-6 and a number";
    return IsWrittenNumber(items[1]) ? "" : "the joint increment is not a number of the wire's form";
  }
  if (verb == "wshift") {
    if (items.size() != 7 || !IsValidVariableName(std::string(items[0]))) return "wshift takes a variable and six numbers";
    for (std::size_t i = 1; i < items.size(); ++i) {
      if (!IsWrittenNumber(items[i])) return "a shift is not a number of the wire's form";
    }
    return "";
  }
  return "unknown command";
}

}  // namespace

bool CheckCommandLine(std::string_view bytes, std::string* problem) {
  if (bytes.size() < kCommandEnd.size() || bytes.substr(bytes.size() - kCommandEnd.size()) != kCommandEnd) {
    *problem = "does not end in a carriage return";
    return false;
  }
  const std::string_view text = bytes.substr(0, bytes.size() - kCommandEnd.size());
  if (text.size() > 200) {
    *problem = "longer than any command";
    return false;
  }
  for (char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u >= 0x7f) {
      *problem = "holds a byte that is not printable ASCII";
      return false;
    }
  }
  const std::string grammar = CommandGrammarProblem(text);
  if (!grammar.empty()) {
    *problem = grammar + " in '" + std::string(text) + "'";
    return false;
  }
  return true;
}

// ---- Reading the line ------------------------------------------------------------------------------------------

ReplyReader::ReplyReader(std::string ash_prompt) : ash_prompt_(std::move(ash_prompt)) {}

void ReplyReader::Feed(std::string_view bytes) {
  for (char c : bytes) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '\r' || c == '\n') {
      // CR LF is one line end; so is a lone CR or a lone LF.
      const bool second_half_of_crlf = c == '\n' && last_was_cr_;
      last_was_cr_ = c == '\r';
      if (second_half_of_crlf) continue;
      if (!partial_.empty()) {
        if (lines_.size() < kMaxLines) {
          lines_.push_back(partial_);
        } else {
          overflow_bytes_ += partial_.size();
        }
      }
      partial_.clear();
      continue;
    }
    last_was_cr_ = false;
    if (!((u >= 0x20 && u < 0x7f) || c == '\t')) {
      ++noise_bytes_;
      continue;
    }
    if (partial_.size() >= kMaxLineBytes) {
      // An endless line: what came is dropped, and the line starts again (a prompt can still end it).
      overflow_bytes_ += partial_.size();
      partial_.clear();
    }
    partial_ += c;
  }
}

PromptKind ReplyReader::prompt() const {
  if (EndsWith(partial_, ash_prompt_)) return PromptKind::kAsh;
  if (EndsWith(partial_, kExitQuestionText)) return PromptKind::kExitQuestion;
  if (EndsWith(partial_, kCrosPrompt)) return PromptKind::kCros;
  return PromptKind::kNone;
}

void ReplyReader::Clear() {
  lines_.clear();
  partial_.clear();
  last_was_cr_ = false;
  noise_bytes_ = 0;
  overflow_bytes_ = 0;
}

// ---- Replies ---------------------------------------------------------------------------------------------------

const char* ErrorKindName(ErrorKind kind) {
  switch (kind) {
    case ErrorKind::kJointLimit: return "joint limit";
    case ErrorKind::kOutOfReach: return "out of reach";
    case ErrorKind::kNotHomed: return "not homed";
    case ErrorKind::kArmPowerOff: return "arm power off";
    case ErrorKind::kNotOnline: return "not online";
    case ErrorKind::kUnknownVariable: return "unknown variable";
    case ErrorKind::kUnknownCommand: return "unknown command";
    case ErrorKind::kBadArguments: return "bad arguments";
    case ErrorKind::kOther: return "controller error";
  }
  return "controller error";
}

std::string ErrorCode(ErrorKind kind, int joint) {
  switch (kind) {
    case ErrorKind::kJointLimit: return "Joint " + std::to_string(joint) + " limit exceeded";
    case ErrorKind::kOutOfReach: return "Location out of reach";
    case ErrorKind::kNotHomed: return "Not homed or not calibrated";
    case ErrorKind::kArmPowerOff: return "Arm power is OFF";
    case ErrorKind::kNotOnline: return "Straight-line moves are possible only in online mode";
    case ErrorKind::kUnknownVariable: return "Location variable not found";
    case ErrorKind::kUnknownCommand: return "Unknown command";
    case ErrorKind::kBadArguments: return "Invalid arguments";
    case ErrorKind::kOther: return "Error";
  }
  return "Error";
}

namespace {

// The kind of a code text, and the joint of a joint-limit error.
ErrorKind ClassifyCode(const std::string& code, int* joint) {
  const std::string lower = Lower(code);
  for (ErrorKind kind : {ErrorKind::kOutOfReach, ErrorKind::kNotHomed, ErrorKind::kArmPowerOff, ErrorKind::kNotOnline,
                         ErrorKind::kUnknownVariable, ErrorKind::kBadArguments}) {
    if (lower == Lower(ErrorCode(kind))) return kind;
  }
  constexpr std::string_view kJoint = "joint ";
  constexpr std::string_view kLimit = " limit exceeded";
  if (lower.size() > kJoint.size() + kLimit.size() && lower.compare(0, kJoint.size(), kJoint) == 0 &&
      EndsWith(lower, kLimit)) {
    const std::string number = lower.substr(kJoint.size(), lower.size() - kJoint.size() - kLimit.size());
    int value = 0;
    const auto result = std::from_chars(number.data(), number.data() + number.size(), value);
    if (result.ec == std::errc() && result.ptr == number.data() + number.size() && value >= 1 &&
        value <= kNumJoints) {
      *joint = value;
      return ErrorKind::kJointLimit;
    }
  }
  return ErrorKind::kOther;
}

// The "  in module './x' at x.r3:65" line that follows an exception line.
bool IsModuleLine(const std::string& line) {
  return Lower(TrimBlanks(line)).compare(0, 10, "in module ") == 0;
}

// "TEXT" of "...'TEXT'<suffix>" at the end of `line` after `prefix`; nullopt when the line is not of that form.
std::optional<std::string> QuotedTail(std::string_view line, std::string_view prefix, std::string_view suffix) {
  if (line.substr(0, prefix.size()) != prefix || !EndsWith(line, suffix)) return std::nullopt;
  const std::string_view inside = line.substr(prefix.size(), line.size() - prefix.size() - suffix.size());
  if (line.size() < prefix.size() + suffix.size() || inside.find('\'') != std::string_view::npos) return std::nullopt;
  return std::string(inside);
}

}  // namespace

std::optional<ControllerError> ParseErrorLine(std::string_view line) {
  ControllerError error;
  error.line = std::string(line);
  // "Process N: exception raised (code = 'TEXT')"
  constexpr std::string_view kProcess = "Process ";
  if (line.substr(0, kProcess.size()) == kProcess) {
    std::string_view rest = line.substr(kProcess.size());
    const std::size_t colon = rest.find(':');
    if (colon == std::string_view::npos || !IsWholeNumberIn(rest.substr(0, colon), 0, 999999)) return std::nullopt;
    rest.remove_prefix(colon + 1);
    const std::optional<std::string> code = QuotedTail(rest, std::string(" ") + std::string(kExceptionMarker), "')");
    if (!code || code->empty()) return std::nullopt;
    error.code = *code;
    error.kind = ClassifyCode(error.code, &error.joint);
    return error;
  }
  if (const std::optional<std::string> verb = QuotedTail(line, "ash: Unknown command '", "'")) {
    error.kind = ErrorKind::kUnknownCommand;
    error.code = std::string(line.substr(5));
    return error;
  }
  return std::nullopt;
}

int FindEcho(std::string_view command, const std::vector<std::string>& lines) {
  if (EndsWith(command, kCommandEnd)) command.remove_suffix(kCommandEnd.size());
  if (command.empty()) return -1;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (lines[i] == command) return static_cast<int>(i);
  }
  return -1;
}

Reply ParseReply(std::string_view command, const std::vector<std::string>& lines) {
  Reply reply;
  // The echo starts the reply; lines before it are the end of an earlier reply that came late.
  const int echo = FindEcho(command, lines);
  reply.echo_seen = echo >= 0;
  reply.stale_lines = echo > 0 ? echo : 0;
  const std::size_t first = static_cast<std::size_t>(echo + 1);
  bool module_line_taken = false;
  for (std::size_t i = first; i < lines.size(); ++i) {
    if (std::optional<ControllerError> error = ParseErrorLine(lines[i])) {
      if (reply.error) reply.problem = "two error lines ('" + reply.error->line + "', '" + lines[i] + "')";
      if (!reply.error) reply.error = std::move(error);
      continue;
    }
    if (reply.error && !module_line_taken && IsModuleLine(lines[i])) {
      module_line_taken = true;
      continue;
    }
    reply.body.push_back(lines[i]);
  }
  if (reply.problem.empty() && reply.error && !reply.body.empty()) {
    reply.problem = "an error line ('" + reply.error->line + "') among other lines ('" + reply.body.front() + "')";
  }
  return reply;
}

std::optional<WhereReading> ParseWhere(Where where, const Reply& reply, std::string* problem) {
  const std::string label = TextOf(where).label;
  if (reply.body.size() != 2) {
    *problem = "a '" + std::string(WhereName(where)) + "' reply is two lines, got " + DescribeBody(reply);
    return std::nullopt;
  }
  const std::optional<std::vector<double>> world = ReadConstantLine(reply.body[0], label + " location: ");
  if (!world) {
    *problem = "'" + reply.body[0] + "' is not \"" + label + " location: {x, y, z, yaw, pitch, roll, e1, e2}\"";
    return std::nullopt;
  }
  const std::optional<std::vector<double>> joints = ReadConstantLine(reply.body[1], label + " joints: #");
  if (!joints) {
    *problem = "'" + reply.body[1] + "' is not \"" + label + " joints: #{j1, ..., j6}\"";
    return std::nullopt;
  }
  WhereReading reading;
  reading.world = LocationOf(*world);
  std::copy(joints->begin(), joints->begin() + kNumJoints, reading.joints_deg.begin());
  return reading;
}

std::optional<WireLocation> ParseHere(const Reply& reply, std::string* problem) {
  const std::optional<std::vector<double>> world =
      reply.body.size() == 1 ? ReadConstantLine(reply.body[0], "Current location: ") : std::nullopt;
  if (!world) {
    *problem = "a 'here' reply is one line \"Current location: {...}\", got " + DescribeBody(reply);
    return std::nullopt;
  }
  return LocationOf(*world);
}

std::optional<int> ParseSpeed(const Reply& reply, std::string* problem) {
  constexpr std::string_view kLabel = "Speed: ";
  if (reply.body.size() == 1 && reply.body[0].compare(0, kLabel.size(), kLabel) == 0) {
    const std::string_view number = std::string_view(reply.body[0]).substr(kLabel.size());
    if (IsWholeNumberIn(number, 1, 100)) return std::stoi(std::string(number));
  }
  *problem = "a 'speed' reply is one line \"Speed: N\" with N from 1 to 100, got " + DescribeBody(reply);
  return std::nullopt;
}

bool ParseSilent(const Reply& reply, std::string* problem) {
  if (reply.body.empty()) return true;
  *problem = "unexpected reply " + DescribeBody(reply);
  return false;
}

// ---- The controller's side -------------------------------------------------------------------------------------

std::string FormatErrorReply(int process, const std::string& code) {
  return Line("Process " + std::to_string(process) + ": " + std::string(kExceptionMarker) + code + "')");
}

std::string FormatUnknownCommandReply(const std::string& verb) { return Line("ash: Unknown command '" + verb + "'"); }

namespace {

// The controller's printing of a number: the host's format, or a text the host cannot read for one it could not
// print (the emulator's arm is never there; a hostile test controller may be).
std::string PrintedNumber(double value) { return FormatWireNumber(value).value_or("overflow"); }

std::string JoinNumbers(const double* values, int count) {
  std::string text;
  for (int i = 0; i < count; ++i) text += (i > 0 ? ", " : "") + PrintedNumber(values[i]);
  return text;
}

std::string LocationConstant(const WireLocation& location) {
  // The two extra axes (a track, a turntable) of a C500C location; the A465 has none.
  const double values[8] = {location.x_mm,   location.y_mm,    location.z_mm,    location.yaw_deg,
                            location.pitch_deg, location.roll_deg, 0.0, 0.0};
  return "{" + JoinNumbers(values, 8) + "}";
}

}  // namespace

std::string FormatWhereReply(Where where, const WhereReading& reading) {
  const std::string label = TextOf(where).label;
  return Line(label + " location: " + LocationConstant(reading.world)) +
         Line(label + " joints: #{" + JoinNumbers(reading.joints_deg.data(), kNumJoints) + "}");
}

std::string FormatHereReply(const WireLocation& location) {
  return Line("Current location: " + LocationConstant(location));
}

std::string FormatSpeedReply(int percent) { return Line("Speed: " + std::to_string(percent)); }

std::string FormatVersionReply() { return Line("Robot: A465, controller: C500C (rmc emulator)"); }

CommandLine SplitCommandLine(std::string_view line) {
  CommandLine command;
  std::string current;
  bool verb_done = false;
  auto flush = [&]() {
    if (current.empty()) return;
    if (!verb_done) {
      command.verb = current;
      verb_done = true;
    } else {
      command.arguments.push_back(current);
    }
    current.clear();
  };
  for (char c : line) {
    if (c == ' ' || c == '\t' || (c == ',' && verb_done)) {
      flush();
    } else {
      current += c;
    }
  }
  flush();
  return command;
}

std::optional<double> ParseWireNumber(std::string_view text) {
  std::string_view digits = text;
  if (!digits.empty() && (digits.front() == '+' || digits.front() == '-')) digits.remove_prefix(1);
  const std::size_t point = digits.find('.');
  const std::string_view whole = digits.substr(0, point);
  const std::string_view fraction = point == std::string_view::npos ? std::string_view() : digits.substr(point + 1);
  auto all_digits = [](std::string_view part) {
    return std::all_of(part.begin(), part.end(), [](char c) { return c >= '0' && c <= '9'; });
  };
  if (whole.empty() || whole.size() > 7 || !all_digits(whole)) return std::nullopt;
  if (point != std::string_view::npos && (fraction.empty() || fraction.size() > 7 || !all_digits(fraction))) {
    return std::nullopt;
  }
  if (text.front() == '+') text.remove_prefix(1);
  double value = 0.0;
  const auto result = std::from_chars(text.data(), text.data() + text.size(), value);
  if (result.ec != std::errc() || result.ptr != text.data() + text.size() || !std::isfinite(value)) {
    return std::nullopt;
  }
  return value;
}

}  // namespace rmc::lab::a465
