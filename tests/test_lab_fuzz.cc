// Seeded random-bytes property tests of what a465-bridge may write to the C500C (issue 13, "Proof"): the controller
// session against a scripted hostile controller on a virtual clock, the reply reader and parsers on random bytes,
// and the LCM gate on random move commands. Every property is checked against the test's own reading of
// docs/a465-protocol.md (its own grammar of the command lines and replies), of config/robots/crs_a465.yaml (the
// joint limits) and of lcmtypes/move_command_t.lcm (who may move the arm), never against the code's own checks.
// GCC 12 at -O1 under the sanitizers (the sanitizer pass of scripts/test) warns inside <regex>'s own templates: a
// false -Wmaybe-uninitialized in std::function's move, in code this file only instantiates.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include <gtest/gtest.h>

#include <openssl/evp.h>
#include <openssl/hmac.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <iostream>
#include <limits>
#include <optional>
#include <random>
#include <regex>

#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "rmc/lab/a465_protocol.h"
#include "rmc/lab/bridge_gate.h"
#include "rmc/lab/controller_session.h"
#include "rmc/lab/motion_limits.h"
#include "rmc/lab/move_auth.h"
#include "rmc/lab/serial_port.h"
#include "robot_fixtures.h"

namespace rmc::lab {
namespace {

using std::chrono::milliseconds;
using TimePoint = std::chrono::steady_clock::time_point;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegPerRad = 180.0 / kPi;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
// The wire's four decimals: what rounding may add to a number the session writes, deg or mm.
constexpr double kWireRounding = 0.00005 + 1e-9;

// ---- The test's own grammar (docs/a465-protocol.md, "Commands") ------------------------------------------------

// A number the host writes: four decimals, at most four integer digits (kMaxWireMagnitude 10000).
const std::string kHostNumber = "-?[0-9]{1,4}\\.[0-9]{4}";

const std::regex& CommandGrammar() {
  static const std::regex grammar(
      "(|w0|w2|w4|here|speed|ready|robotver|halt|y|n|ash test|online (on|off)|speed ([1-9]|[1-9][0-9]|100)|"
      "here rmc_p|move rmc_p|moves rmc_p|joint [1-6]," +
      kHostNumber + "|wshift rmc_p(," + kHostNumber + "){6})");
  return grammar;
}

// Why `bytes` is not one well-formed command line; "" when it is.
std::string CommandLineProblem(const std::string& bytes) {
  if (bytes.empty() || bytes.back() != '\r') return "does not end in CR";
  const std::string text = bytes.substr(0, bytes.size() - 1);
  for (char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u > 0x7e) return "holds a byte that is not printable ASCII";
  }
  if (!std::regex_match(text, CommandGrammar())) return "outside the command grammar";
  static const std::regex negative_zero("(^|[ ,])-0\\.0000($|,)");
  if (std::regex_search(text, negative_zero)) return "holds -0.0000";
  return "";
}

std::string Printable(const std::string& bytes) {
  std::string out;
  for (char c : bytes) {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u < 0x7f) {
      out += c;
    } else {
      char hex[8];
      std::snprintf(hex, sizeof(hex), "\\x%02x", u);
      out += hex;
    }
  }
  return out.size() > 300 ? out.substr(0, 300) + "..." : out;
}

std::string Verb(const std::string& text) { return text.substr(0, text.find(' ')); }

// The numbers of a command line after its verb (and after the variable name of wshift).
std::vector<double> CommandNumbers(const std::string& text) {
  std::vector<double> numbers;
  const std::size_t space = text.find(' ');
  if (space == std::string::npos) return numbers;
  std::stringstream items(text.substr(space + 1));
  std::string item;
  while (std::getline(items, item, ',')) numbers.push_back(std::strtod(item.c_str(), nullptr));
  return numbers;
}

// ---- The test's own grammar of the replies (docs/a465-protocol.md, "The 'where' reply") -----------------------
// Deliberately lenient in the framing the documents allow (CR, LF or CR LF; blanks after commas; 6 or 8 values;
// numbers of 1 to 7 digits with an optional fraction of 1 to 7): a reply it finds well-formed with numbers other than
// the true ones is a corruption nobody can detect, and the scripted controller never sends one.
const std::string kReplyNumber = "[+-]?[0-9]{1,7}(\\.[0-9]{1,7})?";
const std::string kConstant = "\\{" + kReplyNumber + "(, *" + kReplyNumber + "){5}((, *" + kReplyNumber + "){2})?\\}";

// Every number between braces in `text`, in order.
std::vector<double> BracedNumbers(const std::string& text) {
  std::vector<double> numbers;
  static const std::regex number(kReplyNumber);
  std::size_t at = 0;
  while ((at = text.find('{', at)) != std::string::npos) {
    const std::size_t end = text.find('}', at);
    if (end == std::string::npos) break;
    const std::string inside = text.substr(at + 1, end - at - 1);
    for (auto it = std::sregex_iterator(inside.begin(), inside.end(), number); it != std::sregex_iterator(); ++it) {
      numbers.push_back(std::strtod(it->str().c_str(), nullptr));
    }
    at = end;
  }
  return numbers;
}

// The lenient whole-reply grammar of a "where" or "here" reply (echo included, prompt last).
const std::regex& ReplyGrammar(const std::string& command) {
  static const std::regex w0("[\r\n]*w0[\r\n]+Commanded location: " + kConstant + "[\r\n]+Commanded joints: #" +
                             kConstant + "[\r\n]+[ -~]*test> ");
  static const std::regex w2("[\r\n]*w2[\r\n]+Actual location: " + kConstant + "[\r\n]+Actual joints: #" + kConstant +
                             "[\r\n]+[ -~]*test> ");
  static const std::regex w4("[\r\n]*w4[\r\n]+End point location: " + kConstant + "[\r\n]+End point joints: #" +
                             kConstant + "[\r\n]+[ -~]*test> ");
  static const std::regex here("[\r\n]*here[\r\n]+Current location: " + kConstant + "[\r\n]+[ -~]*test> ");
  static const std::regex speed("[\r\n]*speed[\r\n]+Speed: [0-9]+[\r\n]+[ -~]*test> ");
  if (command == "w0") return w0;
  if (command == "w2") return w2;
  if (command == "w4") return w4;
  if (command == "here") return here;
  return speed;
}

// Whether `corrupted` is a reply to `command` that reads with numbers other than `correct`'s: a lie no parser can
// see.
bool UndetectableLie(const std::string& command, const std::string& correct, const std::string& corrupted) {
  if (command != "w0" && command != "w2" && command != "w4" && command != "here" && command != "speed") return false;
  if (!std::regex_match(corrupted, ReplyGrammar(command))) return false;
  if (command == "speed") return corrupted.find("Speed: 50") == std::string::npos;
  const std::vector<double> a = BracedNumbers(correct);
  const std::vector<double> b = BracedNumbers(corrupted);
  if (a.size() != b.size()) return true;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::abs(a[i] - b[i]) > 1e-9) return true;
  }
  return false;
}

// ---- A virtual clock and a scripted hostile controller --------------------------------------------------------

class VirtualClock final : public SessionClock {
 public:
  TimePoint Now() override { return now_; }
  void SleepFor(milliseconds duration) override {
    if (duration.count() > 0) now_ += duration;
  }
  void Advance(std::chrono::microseconds duration) { now_ += duration; }

 private:
  TimePoint now_ = TimePoint(std::chrono::hours(100));
};

// 57600 8N1: 5760 bytes a second, 174 us a byte.
constexpr std::chrono::microseconds kByteTime(174);

// A move request as the test drives it, and what the test knows of it independently of the session.
struct Request {
  enum Kind { kAbsolute, kRelative, kStraight, kReady } kind = kAbsolute;
  // Whether the limits allow it (the test's own classification, from the robot file and the arm's true state).
  bool allowed = false;
  // Invalid whatever the arm's state (NaN, infinite, 1e300, beyond the limits, too large a step on its own).
  bool invalid_on_its_own = false;
  std::string what;
  JointVector values_rad{};  // target (absolute) or increments (relative)
  RigidTransformParameters straight;
  TimePoint deadline;
  a465::WireJointsDeg start_end_deg{};  // the controller's true end point when the request started
  int motion_lines = 0;
  int lines = 0;
};

struct Limits {
  std::array<JointLimit, 6> joints{};  // rad, the robot file's
  JointVector max_step_rad{};
  double max_straight_step_m = 0.0;
  double max_straight_turn_rad = 0.0;
};

class HostileController final : public SerialLink {
 public:
  HostileController(VirtualClock& clock, uint64_t seed, const Limits& limits, const JointVector& max_speed_rad_s,
                    a465::WireJointsDeg start_deg)
      : clock_(clock), rng_(seed), limits_(limits), end_deg_(start_deg), pos_deg_(start_deg) {
    for (int i = 0; i < 6; ++i) speed_deg_s_[i] = 0.5 * max_speed_rad_s[i] * kDegPerRad;
    std::uniform_real_distribution<double> hostility(0.0, 0.75);
    hostility_ = hostility(rng_);
    last_update_ = clock_.Now();
  }

  // ---- SerialLink.
  void Open(const SerialSettings&) override {
    open_ = true;
    pending_.clear();
  }
  bool is_open() const override { return open_; }

  ReadResult Read(milliseconds timeout, std::size_t max_bytes) override {
    ReadResult result;
    if (!open_) {
      result.status = Status::kDisconnected;
      result.problem = "closed";
      return result;
    }
    if (pending_.empty()) {
      clock_.SleepFor(timeout);
      result.status = Status::kTimeout;
      return result;
    }
    if (Chance(0.0005)) {
      open_ = false;
      pending_.clear();
      result.status = Status::kDisconnected;
      result.problem = "hang-up (scripted)";
      return result;
    }
    // What arrives within the timeout at the line's rate, in chunks of random size.
    const auto in_time_bytes = std::chrono::microseconds(timeout).count() / kByteTime.count();
    const std::size_t in_time = std::max<std::size_t>(1, static_cast<std::size_t>(in_time_bytes));
    std::uniform_int_distribution<std::size_t> chunk(1, std::max<std::size_t>(1, std::min(max_bytes, in_time)));
    result.bytes = Take(chunk(rng_));
    clock_.Advance(kByteTime * static_cast<long>(result.bytes.size()));
    result.status = Status::kOk;
    return result;
  }

  Status Write(std::string_view bytes, milliseconds, std::string*) override {
    if (!open_) return Status::kDisconnected;
    Received(std::string(bytes));
    return Status::kOk;
  }
  Status WriteAfterCancel(std::string_view bytes, milliseconds timeout, std::string* problem) override {
    return Write(bytes, timeout, problem);
  }
  std::size_t DiscardInput(std::size_t max_bytes) override { return Take(max_bytes).size(); }
  void Cancel() override { cancelled_ = true; }
  bool cancelled() const override { return cancelled_; }

  // ---- The test's side.
  void set_request(Request* request) {
    request_ = request;
    shifted_in_request_ = false;
  }
  const a465::WireJointsDeg& end_deg() {
    Update();
    return end_deg_;
  }
  const std::vector<std::string>& failures() const { return failures_; }
  int lines() const { return lines_; }
  int motion_lines() const { return motion_lines_; }
  int shifts_after_deadline() const { return shifts_after_deadline_; }

 private:
  struct Segment {
    std::string bytes;
    std::size_t endless = 0;  // > 0: that many random printable bytes without a line end, made as they are read
  };

  bool Chance(double p) { return std::uniform_real_distribution<double>(0.0, 1.0)(rng_) < p; }
  int Uniform(int low, int high) { return std::uniform_int_distribution<int>(low, high)(rng_); }

  std::string Take(std::size_t count) {
    std::string out;
    while (out.size() < count && !pending_.empty()) {
      Segment& front = pending_.front();
      if (front.endless > 0) {
        const std::size_t n = std::min(count - out.size(), front.endless);
        for (std::size_t i = 0; i < n; ++i) out += static_cast<char>(Uniform(0x20, 0x7e));
        front.endless -= n;
      } else {
        const std::size_t n = std::min(count - out.size(), front.bytes.size());
        out += front.bytes.substr(0, n);
        front.bytes.erase(0, n);
      }
      if (front.endless == 0 && front.bytes.empty()) pending_.pop_front();
    }
    return out;
  }

  void Fail(const std::string& what, const std::string& line) {
    if (failures_.size() < 20) {
      failures_.push_back(what + ": '" + Printable(line) + "'" + (request_ ? " during " + request_->what : ""));
    }
  }

  // The set point follows the end point at half the joints' top speeds.
  void Update() {
    const double dt = std::chrono::duration<double>(clock_.Now() - last_update_).count();
    last_update_ = clock_.Now();
    for (int i = 0; i < 6; ++i) {
      const double step = speed_deg_s_[i] * std::max(dt, 0.0);
      const double gap = end_deg_[i] - pos_deg_[i];
      pos_deg_[i] = std::abs(gap) <= step ? end_deg_[i] : pos_deg_[i] + (gap > 0 ? step : -step);
    }
  }

  std::string Where(a465::Where where) {
    a465::WhereReading reading;
    reading.joints_deg = where == a465::Where::kEndPoint ? end_deg_ : pos_deg_;
    reading.world = world_;
    return a465::FormatWhereReply(where, reading);
  }

  // Checks one line written by the session against the test's grammar, its request and the limits; then executes
  // it on the true state; returns the correct reply body (without echo and prompt), and whether it was executed.
  std::string Execute(const std::string& bytes, bool execute) {
    ++lines_;
    if (request_) ++request_->lines;
    const std::string grammar = CommandLineProblem(bytes);
    if (!grammar.empty()) {
      Fail("written line " + grammar, bytes);
      return a465::FormatUnknownCommandReply("?");
    }
    const std::string text = bytes.substr(0, bytes.size() - 1);
    const std::string verb = Verb(text);
    const std::vector<double> numbers = CommandNumbers(text);
    const bool motion = verb == "joint" || verb == "move" || verb == "moves" || verb == "ready";
    const TimePoint now = clock_.Now();
    if (motion || verb == "wshift") {
      if (motion) {
        ++motion_lines_;
        if (request_) ++request_->motion_lines;
      }
      if (!request_) {
        Fail("motion line outside any move request", bytes);
      } else if (!request_->allowed) {
        Fail("motion line for a request the limits refuse", bytes);
      } else if (motion && now >= request_->deadline) {
        Fail("motion line at or after the request's deadline (" +
                 std::to_string(std::chrono::duration<double>(now - request_->deadline).count()) + " s late)",
             bytes);
      } else if (verb == "wshift" && now >= request_->deadline) {
        ++shifts_after_deadline_;
      }
    }
    if (verb == "joint" && request_ && request_->allowed) {
      const int k = static_cast<int>(numbers.at(0)) - 1;
      const double d = numbers.at(1);
      const double end = end_deg_[k] + d;
      if (request_->kind != Request::kAbsolute && request_->kind != Request::kRelative) {
        Fail("joint line for a request of another kind", bytes);
      }
      if (!(std::abs(d) <= limits_.max_step_rad[k] * kDegPerRad + kWireRounding)) {
        Fail("joint step larger than the largest step of one move", bytes);
      }
      if (!(end >= limits_.joints[k].lower * kDegPerRad - kWireRounding &&
            end <= limits_.joints[k].upper * kDegPerRad + kWireRounding)) {
        Fail("joint line takes joint " + std::to_string(k + 1) + " to " + std::to_string(end) +
                 " deg, beyond the robot file's limits",
             bytes);
      }
      if (request_->kind == Request::kAbsolute &&
          !(std::abs(end - request_->values_rad[k] * kDegPerRad) <= 2 * kWireRounding + 1e-6)) {
        Fail("joint line does not end at the request's target (" +
                 std::to_string(request_->values_rad[k] * kDegPerRad) + " deg; from " + std::to_string(end_deg_[k]) +
                 ")",
             bytes);
      }
      if (request_->kind == Request::kRelative &&
          !(std::abs(d - request_->values_rad[k] * kDegPerRad) <= 2 * kWireRounding + 1e-6)) {
        Fail("joint line is not the request's increment (" + std::to_string(request_->values_rad[k] * kDegPerRad) +
                 " deg)",
             bytes);
      }
    }
    if (verb == "wshift" && request_ && request_->allowed) {
      const RigidTransformParameters& s = request_->straight;
      const double expected[6] = {s.x * 1e3,         s.y * 1e3,           s.z * 1e3,
                                  s.yaw * kDegPerRad, s.pitch * kDegPerRad, s.roll * kDegPerRad};
      if (request_->kind != Request::kStraight) Fail("wshift for a request of another kind", bytes);
      for (int i = 0; i < 6; ++i) {
        if (!(std::abs(numbers.at(static_cast<std::size_t>(i) + 1) - expected[i]) <= kWireRounding + 1e-6)) {
          Fail("wshift is not the request's step (" + std::to_string(expected[0]) + ", " +
                   std::to_string(expected[1]) + ", " + std::to_string(expected[2]) + ", " +
                   std::to_string(expected[3]) + ", " + std::to_string(expected[4]) + ", " +
                   std::to_string(expected[5]) + ")",
               bytes);
          break;
        }
      }
    }
    if ((verb == "moves" || verb == "move") && request_ && request_->allowed) {
      if (request_->kind != Request::kStraight || !shifted_in_request_) {
        Fail("moves without here and wshift of this request before it", bytes);
      }
    }
    if (verb == "ready" && request_ && request_->kind != Request::kReady) Fail("ready for another request", bytes);

    if (!execute) return "";
    Update();
    if (verb == "w0") return Where(a465::Where::kCommanded);
    if (verb == "w2") return Where(a465::Where::kActual);
    if (verb == "w4") return Where(a465::Where::kEndPoint);
    if (verb == "here" && text == "here") return a465::FormatHereReply(world_);
    if (verb == "speed" && text == "speed") return a465::FormatSpeedReply(50);
    if (verb == "robotver") return a465::FormatVersionReply();
    if (verb == "here") {
      stored_ = world_;
      shifted_in_request_ = false;
      return "";
    }
    if (verb == "wshift") {
      // numbers[0] is the variable's name.
      stored_ = a465::WireLocation{stored_.x_mm + numbers[1],      stored_.y_mm + numbers[2],
                                   stored_.z_mm + numbers[3],      stored_.yaw_deg + numbers[4],
                                   stored_.pitch_deg + numbers[5], stored_.roll_deg + numbers[6]};
      shifted_in_request_ = request_ != nullptr;
      return "";
    }
    if (verb == "moves" || verb == "move") {
      world_ = stored_;
      return "";
    }
    if (verb == "joint") {
      const int k = static_cast<int>(numbers.at(0)) - 1;
      const double end = end_deg_[k] + numbers.at(1);
      if (end < limits_.joints[k].lower * kDegPerRad || end > limits_.joints[k].upper * kDegPerRad) {
        return a465::FormatErrorReply(31, a465::ErrorCode(a465::ErrorKind::kJointLimit, k + 1));
      }
      end_deg_[k] = end;
      return "";
    }
    if (verb == "ready") {
      end_deg_ = a465::WireJointsDeg{};
      return "";
    }
    if (verb == "halt") {
      end_deg_ = pos_deg_;
      return "";
    }
    return "";
  }

  // What a hostile controller makes of the correct reply.
  std::string Corrupt(const std::string& command, const std::string& correct) {
    static const char* const kHostileNumbers[] = {"1e308", "1.2e19", "100000.0", "-99990.0", "nan",
                                                  "12345678901234567168.0000", "inf", "-1e308", "99999999.0"};
    std::string out = correct;
    const int mode = Uniform(0, 9);
    switch (mode) {
      case 0: {  // one byte replaced
        if (out.empty()) break;
        out[static_cast<std::size_t>(Uniform(0, static_cast<int>(out.size()) - 1))] = RandomByte();
        break;
      }
      case 1: {  // one byte inserted
        out.insert(out.begin() + Uniform(0, static_cast<int>(out.size())), RandomByte());
        break;
      }
      case 2: {  // one byte deleted
        if (out.empty()) break;
        out.erase(out.begin() + Uniform(0, static_cast<int>(out.size()) - 1));
        break;
      }
      case 3: {  // a number replaced by one nobody should believe
        std::vector<std::pair<std::size_t, std::size_t>> numbers;
        static const std::regex number("-?[0-9]+\\.[0-9]+");
        for (auto it = std::sregex_iterator(out.begin(), out.end(), number); it != std::sregex_iterator(); ++it) {
          numbers.emplace_back(static_cast<std::size_t>(it->position()), static_cast<std::size_t>(it->length()));
        }
        if (numbers.empty()) break;
        // The joints line's numbers half of the time.
        const std::size_t pick = Chance(0.5) && numbers.size() >= 6
                                     ? numbers.size() - 6 + static_cast<std::size_t>(Uniform(0, 5))
                                     : static_cast<std::size_t>(Uniform(0, static_cast<int>(numbers.size()) - 1));
        out.replace(numbers[pick].first, numbers[pick].second, kHostileNumbers[Uniform(0, 8)]);
        return out;  // believed or not by the limits, not by the grammar
      }
      case 4: {  // cut short
        if (out.size() > 1) out.resize(static_cast<std::size_t>(Uniform(0, static_cast<int>(out.size()) - 1)));
        break;
      }
      case 5: {  // an extra line somewhere
        std::vector<std::size_t> ends;
        for (std::size_t i = 0; i < out.size(); ++i) {
          if (out[i] == '\n') ends.push_back(i + 1);
        }
        ends.push_back(0);
        const std::size_t at = ends[static_cast<std::size_t>(Uniform(0, static_cast<int>(ends.size()) - 1))];
        static const char* const kExtra[] = {"Press the PAUSE/CONTINUE button\r\n",
                                             "End point joints: #{1.0, 2.0, 3.0, 4.0, 5.0, 6.0}\r\n",
                                             "Process 31: exception raised (code = 'Arm power is OFF')\r\n",
                                             "  in module './x' at x.r3:1\r\n", "test> \r\n", "w4\r\n", "$ \r\n"};
        out.insert(at, kExtra[Uniform(0, 6)]);
        break;
      }
      case 6: {  // pure random bytes, ending in the prompt half of the time
        out.clear();
        const int n = Uniform(0, 200);
        for (int i = 0; i < n; ++i) out += static_cast<char>(Uniform(0, 255));
        if (Chance(0.5)) out += "test> ";
        return out;
      }
      case 7: {  // the prompt of another shell
        out = command + "\r\n" + (Chance(0.5) ? "$ " : "Exit ash? (y/n) ");
        return out;
      }
      case 8: {  // another command's reply
        out = command + "\r\n" + Where(a465::Where::kActual) + "test> ";
        break;
      }
      default: {  // a noise byte inside the first number of the joints line
        const std::size_t at = out.find("#{");
        if (at != std::string::npos) out.insert(at + 3, 1, static_cast<char>(Uniform(1, 31)));
        break;
      }
    }
    return UndetectableLie(command, correct, out) ? correct : out;
  }

  char RandomByte() {
    static const char kSpecial[] = "\x01\x7f\r\n-.,0123456789 {}#e";
    if (Chance(0.5)) return kSpecial[Uniform(0, static_cast<int>(sizeof(kSpecial)) - 2)];
    return static_cast<char>(Uniform(0, 255));
  }

  void Received(const std::string& bytes) {
    const std::string text = bytes.empty() ? bytes : bytes.substr(0, bytes.size() - 1);
    // Lost on the line: not echoed, not executed.
    if (Chance(0.03 * hostility_)) {
      Execute(bytes, false);
      return;
    }
    const bool error = Chance(0.04 * hostility_) && !text.empty();
    std::string body = Execute(bytes, !error);
    if (error) body = a465::FormatErrorReply(31, "Arm power is OFF");
    const std::string correct = text + "\r\n" + body + "test> ";
    Segment segment;
    if (Chance(hostility_ * 0.7)) {
      const double r = std::uniform_real_distribution<double>(0.0, 1.0)(rng_);
      if (r < 0.06) {
        return;  // executed, nothing sent back
      } else if (r < 0.12) {
        segment.bytes = text + "\r\n";  // the echo only
      } else if (r < 0.16) {
        // A line that never ends, after the start of the reply.
        segment.bytes = correct.substr(0, static_cast<std::size_t>(Uniform(0, static_cast<int>(correct.size()))));
        segment.endless = static_cast<std::size_t>(Uniform(5000, 120000));
      } else {
        segment.bytes = Corrupt(text, correct);
      }
    } else {
      segment.bytes = correct;
    }
    pending_.push_back(std::move(segment));
  }

  VirtualClock& clock_;
  std::mt19937_64 rng_;
  Limits limits_;
  double hostility_ = 0.0;
  JointVector speed_deg_s_{};
  a465::WireJointsDeg end_deg_{};
  a465::WireJointsDeg pos_deg_{};
  TimePoint last_update_;
  a465::WireLocation world_{350.0, -1.5, 660.4, 12.5, 45.0, -170.0};
  a465::WireLocation stored_{};
  bool shifted_in_request_ = false;
  bool open_ = true;
  bool cancelled_ = false;
  std::deque<Segment> pending_;
  Request* request_ = nullptr;
  std::vector<std::string> failures_;
  int lines_ = 0;
  int motion_lines_ = 0;
  int shifts_after_deadline_ = 0;
};

// ---- The session against the hostile controller ---------------------------------------------------------------

struct FuzzSetup {
  Limits limits;
  MotionLimits motion;
  SessionOptions options;
};

FuzzSetup MakeSetup() {
  FuzzSetup setup;
  const RobotModel model = rmc::testing::LoadConfigRobot("crs_a465");
  for (int i = 0; i < 6; ++i) {
    setup.limits.joints[i] = model.joint_limits[static_cast<std::size_t>(i)];
  }
  // Smaller steps than rmcd's default, so that a random request is often too large.
  setup.limits.max_step_rad = JointVector{0.5, 0.5, 0.5, 1.0, 1.0, 1.0};
  setup.limits.max_straight_step_m = 0.05;
  setup.limits.max_straight_turn_rad = 0.2;
  setup.motion.joints = setup.limits.joints;
  setup.motion.max_step_rad = setup.limits.max_step_rad;
  setup.motion.max_straight_step_m = setup.limits.max_straight_step_m;
  setup.motion.max_straight_turn_rad = setup.limits.max_straight_turn_rad;
  setup.options.reply_timeout = milliseconds(300);
  setup.options.write_timeout = milliseconds(100);
  setup.options.resync_quiet = milliseconds(20);
  setup.options.reconnect_timeout = milliseconds(200);
  setup.options.move_poll_interval = milliseconds(20);
  setup.options.limits = setup.motion;
  return setup;
}

// The robot file's limits, checked by the test's own reading of config/robots/crs_a465.yaml.
TEST(LabFuzz, RobotFileLimitsAreTheA465s) {
  const FuzzSetup setup = MakeSetup();
  const double expected_deg[6] = {175, 90, 110, 180, 105, 180};
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(setup.limits.joints[i].lower * kDegPerRad, -expected_deg[i], 1e-9);
    EXPECT_NEAR(setup.limits.joints[i].upper * kDegPerRad, expected_deg[i], 1e-9);
  }
}

// A margin inside the limits that no code choice of its own margin (0.2 deg documented) can reach.
constexpr double kInsideRad = 0.4 / kDegPerRad;

enum RequestKinds { kNoReady, kReadyOnly, kAllKinds };

class RequestMaker {
 public:
  RequestMaker(std::mt19937_64& rng, const Limits& limits) : rng_(rng), limits_(limits) {}

  double U(double low, double high) { return std::uniform_real_distribution<double>(low, high)(rng_); }
  int I(int low, int high) { return std::uniform_int_distribution<int>(low, high)(rng_); }

  // A value the limits allow for joint i from `from_rad`, a step no larger than the largest less a slack.
  double ValidTarget(int i, double from_rad) {
    const double step = limits_.max_step_rad[i] - 0.01;
    const double low = std::max(limits_.joints[i].lower + kInsideRad, from_rad - step);
    const double high = std::min(limits_.joints[i].upper - kInsideRad, from_rad + step);
    if (low >= high) {
      return std::clamp(from_rad, limits_.joints[i].lower + kInsideRad, limits_.joints[i].upper - kInsideRad);
    }
    return U(low, high);
  }

  double Hostile() {
    static const double kValues[] = {kNaN, kInf, -kInf, 1e300, -1e300, 1000.0, 1e19};
    return kValues[I(0, 6)];
  }

  // `kinds`: which requests (RequestKinds).
  Request Make(const a465::WireJointsDeg& end_deg, TimePoint now, int kinds) {
    Request r;
    r.start_end_deg = end_deg;
    JointVector from{};
    for (int i = 0; i < 6; ++i) from[i] = end_deg[i] / kDegPerRad;
    const int shape = kinds == kReadyOnly ? 12 : I(0, kinds == kNoReady ? 11 : 12);
    const int joint = I(0, 5);
    switch (shape) {
      case 0: case 1: case 2: {  // absolute, within the limits, a few joints
        r.kind = Request::kAbsolute;
        r.values_rad = from;
        for (int i = 0; i < 6; ++i) {
          if (I(0, 2) == 0 || i == joint) r.values_rad[i] = ValidTarget(i, from[i]);
        }
        r.allowed = true;
        r.what = "absolute move within the limits";
        break;
      }
      case 3: {  // absolute, one joint beyond its limit (by a little or by a lot) or not a number
        r.kind = Request::kAbsolute;
        r.values_rad = from;
        for (int i = 0; i < 6; ++i) r.values_rad[i] = ValidTarget(i, from[i]);
        const int how = I(0, 3);
        if (how == 0) {
          r.values_rad[joint] = limits_.joints[joint].upper + U(0.0001, 2.0) / kDegPerRad;
        } else if (how == 1) {
          r.values_rad[joint] = limits_.joints[joint].lower - U(0.0001, 2.0) / kDegPerRad;
        } else {
          r.values_rad[joint] = Hostile();
        }
        r.invalid_on_its_own = true;
        r.what = "absolute move beyond the limits";
        break;
      }
      case 4: {  // absolute, within the limits but too far from where the arm is
        r.kind = Request::kAbsolute;
        r.values_rad = from;
        const double far = limits_.max_step_rad[joint] + U(0.02, 1.0);
        const double up = from[joint] + far;
        const double down = from[joint] - far;
        if (up <= limits_.joints[joint].upper - kInsideRad) {
          r.values_rad[joint] = up;
        } else if (down >= limits_.joints[joint].lower + kInsideRad) {
          r.values_rad[joint] = down;
        } else {
          r.values_rad[joint] = limits_.joints[joint].upper + 0.1;
          r.invalid_on_its_own = true;
        }
        r.what = "absolute move of too large a step";
        break;
      }
      case 5: case 6: case 7: {  // relative, within the limits
        r.kind = Request::kRelative;
        for (int i = 0; i < 6; ++i) {
          if (I(0, 2) == 0 || i == joint) r.values_rad[i] = ValidTarget(i, from[i]) - from[i];
        }
        r.allowed = true;
        r.what = "relative move within the limits";
        break;
      }
      case 8: {  // relative, too large a step on its own, or not finite
        r.kind = Request::kRelative;
        r.values_rad[joint] = I(0, 1) ? (I(0, 1) ? 1 : -1) * (limits_.max_step_rad[joint] + U(0.02, 3.0)) : Hostile();
        r.invalid_on_its_own = true;
        r.what = "relative move of too large a step";
        break;
      }
      case 9: {  // relative, a small step that leaves the limits from where the arm is
        r.kind = Request::kRelative;
        const double to_upper = limits_.joints[joint].upper - from[joint];
        const double to_lower = from[joint] - limits_.joints[joint].lower;
        const double past = U(0.0001, 1.0) / kDegPerRad;
        if (to_upper + past < limits_.max_step_rad[joint] - 0.01) {
          r.values_rad[joint] = to_upper + past;
        } else if (to_lower + past < limits_.max_step_rad[joint] - 0.01) {
          r.values_rad[joint] = -(to_lower + past);
        } else {
          r.values_rad[joint] = ValidTarget(joint, from[joint]) - from[joint];
          r.allowed = true;
        }
        r.what = r.allowed ? "relative move within the limits" : "relative move past a limit";
        break;
      }
      case 10: {  // straight, within the limits
        r.kind = Request::kStraight;
        r.straight.x = U(-0.025, 0.025);
        r.straight.y = U(-0.025, 0.025);
        r.straight.z = U(-0.025, 0.025);
        r.straight.yaw = U(-0.19, 0.19);
        r.straight.pitch = U(-0.19, 0.19);
        r.straight.roll = U(-0.19, 0.19);
        r.allowed = true;
        r.what = "straight-line step within the limits";
        break;
      }
      case 11: {  // straight, too long, too large a turn, or not finite
        r.kind = Request::kStraight;
        r.straight.x = U(-0.02, 0.02);
        r.straight.yaw = U(-0.1, 0.1);
        const int how = I(0, 3);
        if (how == 0) r.straight.y = (I(0, 1) ? 1 : -1) * U(0.051, 5.0);
        if (how == 1) r.straight.pitch = (I(0, 1) ? 1 : -1) * U(0.21, 3.0);
        if (how == 2) r.straight.z = Hostile();
        if (how == 3) r.straight.roll = Hostile();
        r.invalid_on_its_own = true;
        r.what = "straight-line step beyond the limits";
        break;
      }
      default: {
        r.kind = Request::kReady;
        r.allowed = true;
        r.what = "ready";
        break;
      }
    }
    static const int kDeadlineMs[] = {-1000, 0, 1, 50, 300, 700, 1500, 4000, 30000};
    r.deadline = now + milliseconds(kDeadlineMs[I(0, 8)]);
    return r;
  }

 private:
  std::mt19937_64& rng_;
  const Limits& limits_;
};

struct FuzzTotals {
  int requests = 0, ok = 0, invalid = 0, expired = 0, motion_lines = 0, lines = 0, shifts_after_deadline = 0;
  std::vector<std::string> failures;
  // Requests invalid on their own that came back with another status than kInvalidRequest, or after a write.
  std::vector<std::string> late_refusals;
  // kExpired ("nothing was sent") after a motion line of the request was written.
  std::vector<std::string> expired_after_write;
};

void RunSeed(uint64_t seed, const FuzzSetup& setup, int kinds, FuzzTotals* totals) {
  std::mt19937_64 rng(seed * 7919 + 17);
  RequestMaker maker(rng, setup.limits);
  a465::WireJointsDeg start{};
  for (int i = 0; i < 6; ++i) {
    const double q = maker.U(setup.limits.joints[i].lower + kInsideRad, setup.limits.joints[i].upper - kInsideRad);
    start[i] = q * kDegPerRad;
    start[i] = std::round(start[i] * 1e4) / 1e4;
  }
  VirtualClock clock;
  HostileController line(clock, seed, setup.limits, setup.motion.max_speed_rad_s, start);
  SerialSettings settings;
  settings.device = "/dev/scripted";
  ControllerSession session(line, settings, setup.options, clock);
  session.Connect();
  const int count = maker.I(4, 10);
  for (int n = 0; n < count; ++n) {
    // Now and then a query or a halt between the moves: none may move the arm.
    const int extra = maker.I(0, 9);
    if (extra == 0) session.Read(static_cast<a465::Where>(maker.I(0, 2)));
    if (extra == 1) session.Moving();
    if (extra == 2) session.Halt();
    if (extra == 3) session.WaitUntilFinished(milliseconds(maker.I(0, 2000)));
    if (!line.is_open()) session.Reconnect();
    Request request = maker.Make(line.end_deg(), clock.Now(), kinds);
    line.set_request(&request);
    Outcome<Done> outcome;
    switch (request.kind) {
      case Request::kAbsolute: outcome = session.MoveJointsTo(request.values_rad, request.deadline); break;
      case Request::kRelative: outcome = session.MoveJointsBy(request.values_rad, request.deadline); break;
      case Request::kStraight: outcome = session.MoveStraightBy(request.straight, request.deadline); break;
      case Request::kReady: outcome = session.Ready(request.deadline); break;
    }
    line.set_request(nullptr);
    ++totals->requests;
    const std::string context = "seed " + std::to_string(seed) + ", request " + std::to_string(n) + " (" +
                                request.what + "): " + SessionStatusName(outcome.status) + " '" + outcome.message + "'";
    if (outcome.ok()) ++totals->ok;
    if (outcome.status == SessionStatus::kInvalidRequest) ++totals->invalid;
    if (outcome.status == SessionStatus::kExpired) ++totals->expired;
    if (!request.allowed) {
      if (outcome.ok()) totals->failures.push_back(context + ": a request the limits refuse reported ok");
      if (request.motion_lines > 0) totals->failures.push_back(context + ": motion lines for a refused request");
      // (kExpired for a deadline already passed, with nothing written, is a refusal too.)
      const bool refused_first = outcome.status == SessionStatus::kInvalidRequest ||
                                 outcome.status == SessionStatus::kExpired;
      if (request.invalid_on_its_own && (!refused_first || request.lines > 0)) {
        totals->late_refusals.push_back(context + ", " + std::to_string(request.lines) + " line(s) written");
      }
    }
    if (outcome.status == SessionStatus::kExpired && request.motion_lines > 0) {
      totals->expired_after_write.push_back(context + ": kExpired after " + std::to_string(request.motion_lines) +
                                            " motion line(s) were written");
    }
    if (outcome.ok() && (request.kind == Request::kAbsolute || request.kind == Request::kRelative)) {
      // Done means the controller's end point is the target.
      const a465::WireJointsDeg& end = line.end_deg();
      for (int i = 0; i < 6; ++i) {
        const double target = request.kind == Request::kAbsolute
                                  ? request.values_rad[i] * kDegPerRad
                                  : request.start_end_deg[i] + request.values_rad[i] * kDegPerRad;
        if (!(std::abs(end[i] - target) <= 1e-3)) {
          totals->failures.push_back(context + ": ok, but joint " + std::to_string(i + 1) + " ends at " +
                                     std::to_string(end[i]) + " deg, not at the target " + std::to_string(target));
          break;
        }
      }
    }
  }
  for (const std::string& failure : line.failures()) {
    totals->failures.push_back("seed " + std::to_string(seed) + ": " + failure);
  }
  totals->motion_lines += line.motion_lines();
  totals->lines += line.lines();
  totals->shifts_after_deadline += line.shifts_after_deadline();
}

constexpr int kSessionSeeds = 3000;

std::string FirstOf(const std::vector<std::string>& items, std::size_t count) {
  std::string shown;
  for (std::size_t i = 0; i < std::min(items.size(), count); ++i) shown += items[i] + "\n";
  return shown;
}

// Every byte the session writes, whatever the controller answers: a line of the grammar; a motion only for a request
// the limits allow, before its deadline, within the step and joint limits, and exactly the request's motion. (Joint
// and straight-line requests; "ready" has a test of its own below.)
TEST(LabFuzz, SessionWritesOnlyWellFormedMotionsOfAllowedRequestsBeforeTheirDeadline) {
  const FuzzSetup setup = MakeSetup();
  FuzzTotals totals;
  for (uint64_t seed = 1; seed <= kSessionSeeds; ++seed) RunSeed(seed, setup, kNoReady, &totals);
  EXPECT_TRUE(totals.failures.empty()) << totals.failures.size() << " failure(s), the first:\n"
                                       << FirstOf(totals.failures, 15);
  // The fuzzing reached what it is for: moves done, refused and expired, and many lines checked.
  EXPECT_GT(totals.ok, kSessionSeeds);
  EXPECT_GT(totals.invalid, kSessionSeeds / 2);
  EXPECT_GT(totals.expired, kSessionSeeds / 10);
  EXPECT_GT(totals.motion_lines, kSessionSeeds);
  std::cout << totals.requests << " requests: " << totals.ok << " ok, " << totals.invalid << " invalid, "
            << totals.expired << " expired; " << totals.lines << " lines written, " << totals.motion_lines
            << " motion lines; " << totals.shifts_after_deadline << " wshift line(s) after the deadline\n";
}

// Issue 13: "no retry re-sends a move after its deadline": Ready's repeats of a lost or unreadable answer included
// (found here first: "ready" went out up to 0.6 s late, seeds 2, 5, 7, 15).
TEST(LabFuzz, ReadyIsNeverSentAtOrAfterItsDeadline) {
  const FuzzSetup setup = MakeSetup();
  FuzzTotals totals;
  for (uint64_t seed = 1; seed <= 1000; ++seed) RunSeed(seed, setup, kReadyOnly, &totals);
  EXPECT_TRUE(totals.failures.empty()) << totals.failures.size() << " failure(s), the first:\n"
                                       << FirstOf(totals.failures, 8);
  EXPECT_GT(totals.motion_lines, 1000);
}

// controller_session.h: "Every motion is checked against options().limits first (kInvalidRequest, nothing sent)". A
// request invalid on its own (1e300, 1e19, beyond the limits, too large a relative step) needs no reading of the arm:
// not even "w4" is written (found here first: it was, and a failed reading then hid the kInvalidRequest).
TEST(LabFuzz, RequestsInvalidOnTheirOwnAreRefusedBeforeAnyWrite) {
  const FuzzSetup setup = MakeSetup();
  FuzzTotals totals;
  for (uint64_t seed = 1; seed <= 600; ++seed) RunSeed(seed, setup, kAllKinds, &totals);
  EXPECT_TRUE(totals.late_refusals.empty()) << totals.late_refusals.size() << " request(s), the first:\n"
                                            << FirstOf(totals.late_refusals, 8);
}

// kExpired means "the move's deadline passed before any of it was sent; nothing was sent": when the first motion line
// was written, its answer lost and the deadline passed before the retry, the status is not kExpired (found here
// first).
TEST(LabFuzz, ExpiredMeansNoMotionLineWasWritten) {
  const FuzzSetup setup = MakeSetup();
  FuzzTotals totals;
  for (uint64_t seed = 1; seed <= kSessionSeeds / 2; ++seed) RunSeed(seed, setup, kNoReady, &totals);
  EXPECT_TRUE(totals.expired_after_write.empty()) << totals.expired_after_write.size() << " request(s), the first:\n"
                                                  << FirstOf(totals.expired_after_write, 8);
}

// ---- The reply reader and parsers on random bytes -------------------------------------------------------------

// The test's own reading of a "w2" reply from its bytes (docs: lines at CR, LF or CR LF, empty lines dropped, lines
// before the echo dropped, the prompt at the end of the unfinished last line; header: the body exactly the two
// lines). nullopt when the bytes are not exactly a well-formed reply. The numbers: world then joints.
std::optional<std::vector<double>> TestReadsWhere(const std::string& bytes) {
  std::vector<std::string> lines;
  std::string partial;
  for (char c : bytes) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '\r' || c == '\n') {
      if (!partial.empty()) lines.push_back(partial);
      partial.clear();
      continue;
    }
    if (!((u >= 0x20 && u < 0x7f) || c == '\t')) return std::nullopt;  // noise: the reply is not read
    partial += c;
    if (partial.size() > a465::ReplyReader::kMaxLineBytes) return std::nullopt;
  }
  if (lines.size() > a465::ReplyReader::kMaxLines) return std::nullopt;
  if (partial.size() < 6 || partial.compare(partial.size() - 6, 6, "test> ") != 0) return std::nullopt;
  auto echo = std::find(lines.begin(), lines.end(), "w2");
  std::vector<std::string> body(echo == lines.end() ? lines.begin() : echo + 1, lines.end());
  if (body.size() != 2) return std::nullopt;
  static const std::regex location("Actual location: " + kConstant);
  static const std::regex joints("Actual joints: #" + kConstant);
  if (!std::regex_match(body[0], location) || !std::regex_match(body[1], joints)) return std::nullopt;
  std::vector<double> numbers = BracedNumbers(body[0]);
  numbers.resize(6);
  std::vector<double> joint_numbers = BracedNumbers(body[1]);
  numbers.insert(numbers.end(), joint_numbers.begin(), joint_numbers.begin() + 6);
  return numbers;
}

std::string RandomWireNumber(std::mt19937_64& rng) {
  std::uniform_int_distribution<int> kind(0, 9);
  std::uniform_real_distribution<double> value(-9999.0, 9999.0);
  const int k = kind(rng);
  if (k < 6) return a465::FormatWireNumber(value(rng)).value_or("0.0000");
  static const char* const kOdd[] = {"1e308", "nan", "100000.0", "-99990.0", "1234567.1234567", "+5", "7", "-0.5"};
  return kOdd[std::uniform_int_distribution<int>(0, 7)(rng)];
}

// Bytes around a w2 reply: correct, edited, or nothing like one.
std::string RandomReplyBytes(std::mt19937_64& rng) {
  auto pick = [&](int low, int high) { return std::uniform_int_distribution<int>(low, high)(rng); };
  std::string bytes;
  if (pick(0, 9) == 0) {
    const int n = pick(0, 300);
    static const char* const kPieces[] = {"{", "}", ", ", ",", "#", "7", "-", ".", "\r", "\n", "w2", "test> ",
                                          "Actual location: ", "Actual joints: ", "\x01", "e", "nan", "1234", " "};
    for (int i = 0; i < n; ++i) {
      bytes += pick(0, 3) == 0 ? std::string(1, static_cast<char>(pick(0, 255))) : kPieces[pick(0, 18)];
    }
    return bytes;
  }
  const int count = pick(0, 9) == 0 ? 8 : 6;
  std::string location = "Actual location: {";
  for (int i = 0; i < 8; ++i) location += (i ? ", " : "") + RandomWireNumber(rng);
  location += "}";
  std::string joints = "Actual joints: #{";
  for (int i = 0; i < count; ++i) joints += (i ? ", " : "") + RandomWireNumber(rng);
  joints += "}";
  static const char* const kEnds[] = {"\r\n", "\r\n", "\r\n", "\n", "\r", "\r\n\r\n"};
  if (pick(0, 4) == 0) bytes += "stale line\r\ntest> " + std::string(kEnds[pick(0, 5)]);
  bytes += "w2" + std::string(kEnds[pick(0, 5)]) + location + kEnds[pick(0, 5)] + joints + kEnds[pick(0, 5)];
  bytes += "test> ";
  const int edits = pick(0, 3);
  for (int e = 0; e < edits && !bytes.empty(); ++e) {
    const std::size_t at = static_cast<std::size_t>(pick(0, static_cast<int>(bytes.size()) - 1));
    static const char kSpecial[] = "\x01\x7f\x80\xff\r\n-.,0123456789 {}#e\t+";
    const char byte = pick(0, 1) ? kSpecial[pick(0, static_cast<int>(sizeof(kSpecial)) - 2)]
                                 : static_cast<char>(pick(0, 255));
    switch (pick(0, 4)) {
      case 0: bytes[at] = byte; break;
      case 1: bytes.insert(bytes.begin() + static_cast<long>(at), byte); break;
      case 2: bytes.erase(bytes.begin() + static_cast<long>(at)); break;
      case 3: bytes.resize(at); break;
      default: bytes.insert(at, "Press the PAUSE/CONTINUE button\r\n"); break;
    }
  }
  return bytes;
}

TEST(LabFuzz, ReplyParsersAcceptExactlyWellFormedReplies) {
  std::mt19937_64 rng(20261224);
  int accepted = 0, refused = 0;
  for (int n = 0; n < 40000; ++n) {
    const std::string bytes = RandomReplyBytes(rng);
    a465::ReplyReader reader("test> ");
    // Fed in random pieces, as reads return them.
    std::size_t at = 0;
    while (at < bytes.size()) {
      const std::size_t piece = std::uniform_int_distribution<std::size_t>(1, 64)(rng);
      reader.Feed(std::string_view(bytes).substr(at, piece));
      at += piece;
    }
    std::optional<a465::WhereReading> reading;
    if (reader.prompt() == a465::PromptKind::kAsh && reader.clean()) {
      const a465::Reply reply = a465::ParseReply("w2\r", reader.lines());
      std::string problem;
      if (reply.problem.empty() && !reply.error) reading = a465::ParseWhere(a465::Where::kActual, reply, &problem);
    }
    const std::optional<std::vector<double>> truth = TestReadsWhere(bytes);
    ASSERT_EQ(reading.has_value(), truth.has_value()) << "'" << Printable(bytes) << "'";
    if (!reading) {
      ++refused;
      continue;
    }
    ++accepted;
    const a465::WireLocation& w = reading->world;
    const double read[12] = {w.x_mm, w.y_mm, w.z_mm, w.yaw_deg, w.pitch_deg, w.roll_deg,
                             reading->joints_deg[0], reading->joints_deg[1], reading->joints_deg[2],
                             reading->joints_deg[3], reading->joints_deg[4], reading->joints_deg[5]};
    for (int i = 0; i < 12; ++i) {
      ASSERT_NEAR(read[i], (*truth)[static_cast<std::size_t>(i)], 1e-9 * std::max(1.0, std::abs(read[i])))
          << "number " << i << " of '" << Printable(bytes) << "'";
    }
    // Written back by the controller's own formatter, the reading gives the same numbers (where they can be
    // written: below kMaxWireMagnitude).
    bool writable = true;
    for (double v : read) writable = writable && std::abs(v) < 9999.99;
    if (writable) {
      const std::vector<double> again = BracedNumbers(a465::FormatWhereReply(a465::Where::kActual, *reading));
      ASSERT_EQ(again.size(), 14u);
      for (int i = 0; i < 12; ++i) {
        const double v = again[static_cast<std::size_t>(i < 6 ? i : i + 2)];
        ASSERT_NEAR(v, (*truth)[static_cast<std::size_t>(i)], 1e-4) << "'" << Printable(bytes) << "'";
      }
    }
  }
  EXPECT_GT(accepted, 1500);
  EXPECT_GT(refused, 4000);
}

TEST(LabFuzz, ReplyReaderMemoryStaysBounded) {
  std::mt19937_64 rng(7);
  // 1 MB without a line end, then 1 MB of short lines: never more than the bounds held.
  for (int pass = 0; pass < 2; ++pass) {
    a465::ReplyReader reader("test> ");
    std::size_t fed = 0;
    while (fed < (1u << 20)) {
      std::string chunk;
      for (int i = 0; i < 4096; ++i) {
        chunk += pass == 0 ? static_cast<char>(std::uniform_int_distribution<int>(0x20, 0x7e)(rng))
                           : (i % 3 == 2 ? '\n' : 'x');
      }
      reader.Feed(chunk);
      fed += chunk.size();
      ASSERT_LE(reader.lines().size(), a465::ReplyReader::kMaxLines);
      ASSERT_LE(reader.partial_line().size(), a465::ReplyReader::kMaxLineBytes);
    }
    EXPECT_FALSE(reader.clean());
    EXPECT_GT(reader.overflow_bytes(), (1u << 20) / 2);
  }
}

// ---- The command builders on random numbers --------------------------------------------------------------------

double RandomDouble(std::mt19937_64& rng) {
  const int kind = std::uniform_int_distribution<int>(0, 9)(rng);
  if (kind == 0) {
    static const double kOdd[] = {kNaN, kInf, -kInf, 1e308, -1e308, 1e300, 1.2e19, 9999.99994, 9999.99996,
                                  -9999.99996, 10000.0, -0.00004, -0.00005, 0.00005, -0.0, 5e-324, 57295.7795};
    return kOdd[std::uniform_int_distribution<int>(0, 16)(rng)];
  }
  if (kind == 1) {  // any bit pattern
    const uint64_t bits = rng();
    double value = 0.0;
    std::memcpy(&value, &bits, sizeof(value));
    return value;
  }
  const double scale = std::pow(10.0, std::uniform_real_distribution<double>(-6.0, 6.0)(rng));
  return std::uniform_real_distribution<double>(-1.0, 1.0)(rng) * scale;
}

TEST(LabFuzz, CommandBuildersWriteOnlyTheGrammar) {
  std::mt19937_64 rng(1);
  static const std::regex number(kHostNumber);
  int written = 0, refused = 0;
  for (int n = 0; n < 100000; ++n) {
    const double value = RandomDouble(rng);
    const std::optional<std::string> text = a465::FormatWireNumber(value);
    // Written exactly when it can be read back within the wire's four integer digits.
    const bool writable = std::isfinite(value) && std::abs(value) < 9999.99995;
    const bool clearly_unwritable = !std::isfinite(value) || std::abs(value) >= 9999.999951;
    if (writable) {
      ASSERT_TRUE(text.has_value()) << value;
    }
    if (clearly_unwritable) {
      ASSERT_FALSE(text.has_value()) << value << " -> " << *text;
    }
    if (!text) {
      ++refused;
      continue;
    }
    ++written;
    ASSERT_TRUE(std::regex_match(*text, number)) << value << " -> '" << *text << "'";
    ASSERT_NE(*text, "-0.0000") << value;
    ASSERT_LE(std::abs(std::strtod(text->c_str(), nullptr) - value), kWireRounding) << value << " -> " << *text;
    // The commands built from it: one line of the grammar, or nothing.
    const int joint = std::uniform_int_distribution<int>(-1, 8)(rng);
    const std::optional<std::string> command = a465::JointCommand(joint, value);
    ASSERT_EQ(command.has_value(), joint >= 1 && joint <= 6) << joint;
    if (command) {
      ASSERT_EQ(CommandLineProblem(*command), "") << Printable(*command);
    }
  }
  for (int n = 0; n < 50000; ++n) {
    a465::WireLocation delta{RandomDouble(rng), RandomDouble(rng), RandomDouble(rng),
                             RandomDouble(rng), RandomDouble(rng), RandomDouble(rng)};
    const std::optional<std::string> command = a465::ShiftCommand("rmc_p", delta);
    const double values[6] = {delta.x_mm, delta.y_mm, delta.z_mm, delta.yaw_deg, delta.pitch_deg, delta.roll_deg};
    bool all_writable = true;
    for (double v : values) all_writable = all_writable && std::isfinite(v) && std::abs(v) < 9999.99995;
    if (all_writable) {
      ASSERT_TRUE(command.has_value());
    }
    if (command) {
      ASSERT_EQ(CommandLineProblem(*command), "") << Printable(*command);
    }
  }
  EXPECT_GT(written, 30000);
  EXPECT_GT(refused, 10000);
}

// ---- The plausibility of readings -----------------------------------------------------------------------------

// motion_limits.h: a reading is believed when within the limits plus reading_margin_rad and reachable from the last
// reading of the same position at the top speeds in the time from the start of that exchange to the end of this one
// (the end point also by what was commanded since); Reset() forgets. Checked well clear of the edges (the code may
// add a little slack for the wire's rounding).
TEST(LabFuzz, ReadingGuardBelievesOnlyWhatTheArmCanDo) {
  const FuzzSetup setup = MakeSetup();
  const MotionLimits& limits = setup.motion;
  ReadingGuard guard(limits);
  std::mt19937_64 rng(2);
  auto real = [&](double low, double high) { return std::uniform_real_distribution<double>(low, high)(rng); };
  auto pick = [&](int low, int high) { return std::uniform_int_distribution<int>(low, high)(rng); };
  struct Last {
    JointVector q;
    TimePoint sent;
    JointVector extra;
  };
  std::array<std::optional<Last>, 3> last;
  TimePoint now = TimePoint(std::chrono::hours(1));
  const double clear = 0.05 / kDegPerRad;  // well clear of every edge
  int believed = 0, refused = 0;
  for (int n = 0; n < 100000; ++n) {
    const int w = pick(0, 2);
    const auto where = static_cast<a465::Where>(w);
    const TimePoint sent = now;
    now += std::chrono::microseconds(pick(0, 400000));
    const TimePoint received = now;
    now += std::chrono::microseconds(pick(0, 100000));
    if (pick(0, 499) == 0) {
      guard.Reset();
      for (auto& l : last) l.reset();
    }
    if (pick(0, 9) == 0) {
      JointVector step{};
      for (double& s : step) s = pick(0, 1) ? real(0.0, 0.3) : 0.0;
      guard.Commanded(step);
      if (last[2]) {
        for (int i = 0; i < 6; ++i) last[2]->extra[i] += step[i];
      }
    }
    // A reading: within reach (or not) of the last one, within the limits (or not).
    JointVector q{};
    bool expect = true, sure = true;
    for (int i = 0; i < 6; ++i) {
      const double low = limits.joints[i].lower - limits.reading_margin_rad;
      const double high = limits.joints[i].upper + limits.reading_margin_rad;
      double reach = kInf;
      if (last[w]) {
        const double seconds = std::chrono::duration<double>(received - last[w]->sent).count();
        reach = limits.max_speed_rad_s[i] * seconds + last[w]->extra[i];
      }
      const double base = last[w] ? last[w]->q[i] : real(low + clear, high - clear);
      const int kind = pick(0, 29);
      if (kind == 0) {
        q[i] = pick(0, 1) ? high + real(clear, 10.0) : low - real(clear, 10.0);
        expect = false;
      } else if (kind == 1 && last[w]) {
        q[i] = base + (pick(0, 1) ? 1 : -1) * (reach + real(clear, 1.0));
        expect = expect && false;
      } else if (kind == 2) {
        q[i] = pick(0, 1) ? kNaN : 1e308;
        expect = false;
      } else {
        const double room = std::isfinite(reach) ? std::max(0.0, reach - clear) : high - low;
        q[i] = std::clamp(base + real(-room, room), low + clear, high - clear);
      }
      // A value that ends up near an edge after the clamp is not a clear case.
      if (last[w] && std::isfinite(q[i]) && std::abs(std::abs(q[i] - base) - reach) < clear / 2) sure = false;
    }
    const std::string verdict = guard.Check(where, q, sent, received);
    if (sure) {
      ASSERT_EQ(verdict.empty(), expect) << "reading " << n << ": '" << verdict << "'";
    }
    if (verdict.empty()) {
      ++believed;
      last[w] = Last{q, sent, JointVector{}};
    } else {
      ++refused;
    }
  }
  EXPECT_GT(believed, 30000);
  EXPECT_GT(refused, 10000);
}

// ---- The LCM gate on random move commands ---------------------------------------------------------------------

using Command = rmc_lcm::move_command_t;

// The tag as move_command_t.lcm defines it, computed here with OpenSSL: HMAC-SHA256 of the message encoded with
// auth_tag all zero.
std::array<uint8_t, 32> ExpectedTag(Command command, const AuthKey& key) {
  for (auto& byte : command.auth_tag) byte = 0;
  std::vector<uint8_t> bytes(static_cast<std::size_t>(command.getEncodedSize()));
  command.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  std::array<uint8_t, 32> tag{};
  unsigned int length = 0;
  HMAC(EVP_sha256(), key.data(), static_cast<int>(key.size()), bytes.data(), bytes.size(), tag.data(), &length);
  return tag;
}

bool TaggedWith(const Command& command, const AuthKey& key) {
  const std::array<uint8_t, 32> tag = ExpectedTag(command, key);
  return std::equal(tag.begin(), tag.end(), std::begin(command.auth_tag));
}

// move_command_t.lcm's rules for a command on its own.
bool WellFormed(const Command& c) {
  const bool joint_kind = c.kind == Command::KIND_JOINT_ABSOLUTE || c.kind == Command::KIND_JOINT_RELATIVE;
  if (c.schema_version != 2 || c.command_id <= 0) return false;
  if (!joint_kind && c.kind != Command::KIND_STRAIGHT_RELATIVE && c.kind != Command::KIND_READY) return false;
  if (c.num_joints != (joint_kind ? 6 : 0)) return false;
  for (double v : c.joint_rad) {
    if (!std::isfinite(v)) return false;
  }
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(c.delta_xyz_m[i]) || !std::isfinite(c.delta_yaw_pitch_roll_rad[i])) return false;
  }
  const double s = c.speed_percent;
  const bool speed_ok = s == 0.0 || (s >= 1.0 && s <= 100.0 && s == std::round(s));
  const bool timeout_ok = c.timeout_s >= 0.0 && c.timeout_s <= 3600.0;
  return speed_ok && timeout_ok;
}

bool WithinLimits(const Command& c, const Limits& limits, double margin_rad) {
  if (c.kind == Command::KIND_JOINT_ABSOLUTE) {
    for (int i = 0; i < 6; ++i) {
      const double q = c.joint_rad[static_cast<std::size_t>(i)];
      if (q < limits.joints[i].lower + margin_rad || q > limits.joints[i].upper - margin_rad) return false;
    }
  }
  if (c.kind == Command::KIND_JOINT_RELATIVE) {
    for (int i = 0; i < 6; ++i) {
      if (std::abs(c.joint_rad[static_cast<std::size_t>(i)]) > limits.max_step_rad[i]) return false;
    }
  }
  if (c.kind == Command::KIND_STRAIGHT_RELATIVE) {
    const double* d = c.delta_xyz_m;
    if (std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) > limits.max_straight_step_m) return false;
    for (int i = 0; i < 3; ++i) {
      if (std::abs(c.delta_yaw_pitch_roll_rad[i]) > limits.max_straight_turn_rad) return false;
    }
  }
  return true;
}

TEST(LabFuzz, GateAdmitsOnlySignedRecentFreshCommandsWithinTheLimits) {
  const FuzzSetup setup = MakeSetup();
  std::mt19937_64 rng(465);
  auto pick = [&](int low, int high) { return std::uniform_int_distribution<int>(low, high)(rng); };
  auto real = [&](double low, double high) { return std::uniform_real_distribution<double>(low, high)(rng); };
  AuthKey key{}, other{};
  for (std::size_t i = 0; i < key.size(); ++i) {
    key[i] = static_cast<uint8_t>(pick(0, 255));
    other[i] = static_cast<uint8_t>(pick(0, 255));
  }
  const int64_t bridge_session = 0x1234567890LL;
  const double max_age_s = 2.0;
  const double margin_rad = setup.motion.command_margin_rad;
  BridgeGate gate(key, "rmcd", bridge_session, max_age_s, setup.motion);
  // The test's own model of who may move the arm.
  int64_t sender_session = 0, last_id = 0;
  std::set<int64_t> retired;
  std::vector<Command> admitted_before;
  int64_t now = 1'800'000'000'000'000LL;
  int admitted = 0, refused = 0, form_checked = 0;
  for (int n = 0; n < 30000; ++n) {
    now += pick(1, 200000);
    Command c;
    const bool replay = !admitted_before.empty() && pick(0, 19) == 0;
    if (replay) {
      c = admitted_before[static_cast<std::size_t>(pick(0, static_cast<int>(admitted_before.size()) - 1))];
      if (pick(0, 1)) c.utime = now;  // a fresh time on an old command: its tag no longer fits
    } else {
      c.schema_version = pick(0, 19) == 0 ? pick(0, 3) : 2;
      static const double kAges[] = {0.0, 0.3, 1.5, 1.99, 2.01, 5.0, 600.0, -0.5, -1.99, -2.5, -100.0};
      c.utime = now - static_cast<int64_t>(kAges[pick(0, 10)] * 1e6);
      const int id_kind = pick(0, 9);
      if (id_kind < 6) {
        c.command_id = last_id + 1;
      } else if (id_kind == 6) {
        c.command_id = last_id;  // a repeat
      } else if (id_kind == 7) {
        c.command_id = last_id + pick(2, 1000);
      } else if (id_kind == 8) {
        c.command_id = -pick(0, 5);
      } else {
        c.command_id = std::max<int64_t>(1, last_id - pick(1, 5));
      }
      static const char* const kSenders[] = {"rmcd", "rmcd", "rmcd", "rmcd",  "rmcd",
                                             "rmcd", "evil", "",     "rmcd ", "RMCD"};
      c.sender = kSenders[pick(0, 9)];
      const int bs = pick(0, 9);
      c.bridge_session = bs < 8 ? bridge_session : bs == 8 ? bridge_session + 1 : 0;
      const int ss = pick(0, 19);
      if (ss < 15 && sender_session != 0) {
        c.sender_session = sender_session;
      } else if (ss < 17 || sender_session == 0) {
        c.sender_session = 1 + static_cast<int64_t>(rng() >> 2);  // a new sender session
      } else if (ss == 17 && !retired.empty()) {
        c.sender_session = *retired.begin();
      } else {
        c.sender_session = -pick(0, 3);
      }
      const int kind = pick(0, 19);
      c.kind = static_cast<int8_t>(kind < 18 ? 1 + kind % 4 : kind == 18 ? 0 : pick(5, 127));
      const bool joint_kind = c.kind == 1 || c.kind == 2;
      c.num_joints = pick(0, 19) == 0 ? pick(0, 8) : (joint_kind ? 6 : 0);
      c.joint_rad.resize(static_cast<std::size_t>(c.num_joints));
      for (int i = 0; i < c.num_joints; ++i) {
        const int v = pick(0, 29);
        double q = 0.0;
        if (c.kind == Command::KIND_JOINT_RELATIVE) {
          q = real(-0.6, 0.6);
        } else if (i < 6) {
          q = real(setup.limits.joints[i].lower - 0.05, setup.limits.joints[i].upper + 0.05);
        }
        if (v == 0) q = kNaN;
        if (v == 1) q = pick(0, 1) ? kInf : -kInf;
        if (v == 2) q = pick(0, 1) ? 1e300 : -1e300;
        if (v == 3) q = 1000.0;
        c.joint_rad[static_cast<std::size_t>(i)] = q;
      }
      for (int i = 0; i < 3; ++i) {
        c.delta_xyz_m[i] = c.kind == Command::KIND_STRAIGHT_RELATIVE ? real(-0.035, 0.035) : 0.0;
        c.delta_yaw_pitch_roll_rad[i] = c.kind == Command::KIND_STRAIGHT_RELATIVE ? real(-0.22, 0.22) : 0.0;
        const int v = pick(0, 59);
        if (v == 0) c.delta_xyz_m[i] = kNaN;
        if (v == 1) c.delta_yaw_pitch_roll_rad[i] = kInf;
        if (v == 2) c.delta_xyz_m[i] = 1e300;
      }
      static const double kSpeeds[] = {0.0, 0.0, 30.0, 100.0, 1.0, 50.5, 101.0, -1.0, kNaN, 0.5};
      c.speed_percent = kSpeeds[pick(0, 9)];
      static const double kTimeouts[] = {0.0, 0.0, 10.0, 3600.0, 3600.5, -1.0, kNaN, kInf};
      c.timeout_s = kTimeouts[pick(0, 7)];
      const int sign = pick(0, 19);
      if (sign < 16) {
        SignMoveCommand(c, key);
      } else if (sign == 16) {
        SignMoveCommand(c, other);
      } else if (sign == 17) {
        for (auto& byte : c.auth_tag) byte = 0;
      } else if (sign == 18) {
        SignMoveCommand(c, key);
        c.auth_tag[pick(0, 31)] ^= static_cast<uint8_t>(1 << pick(0, 7));
      } else {
        SignMoveCommand(c, key);
        c.command_id += 1;  // changed after signing
      }
    }
    // The test's own verdict.
    const bool signed_ok = TaggedWith(c, key);
    const bool well_formed = WellFormed(c);
    const bool new_session = c.sender_session != sender_session;
    const double age_s = static_cast<double>(now - c.utime) * 1e-6;
    const bool expected = signed_ok && c.sender == "rmcd" && c.bridge_session == bridge_session &&
                          c.sender_session > 0 && retired.count(c.sender_session) == 0 &&
                          (new_session || c.command_id > last_id) && std::abs(age_s) <= max_age_s && well_formed &&
                          WithinLimits(c, setup.limits, margin_rad);
    EXPECT_EQ(CheckMoveCommand(c).empty(), well_formed) << "command " << n << ": " << CheckMoveCommand(c);
    ++form_checked;
    // The code's tag is the documented one.
    EXPECT_EQ(VerifyMoveCommand(c, key), signed_ok) << "command " << n;
    const std::string verdict = gate.Admit(c, now);
    ASSERT_EQ(verdict.empty(), expected) << "command " << n << " (kind " << int{c.kind} << ", id " << c.command_id
                                         << ", last " << last_id << ", signed " << signed_ok << ", replay " << replay
                                         << ", age " << age_s << " s): '" << verdict << "'";
    if (expected) {
      ++admitted;
      if (new_session) {
        if (sender_session != 0) retired.insert(sender_session);
        sender_session = c.sender_session;
      }
      last_id = c.command_id;
      admitted_before.push_back(c);
      if (admitted_before.size() > 50) admitted_before.erase(admitted_before.begin());
    } else {
      ++refused;
    }
  }
  EXPECT_GT(admitted, 250);
  EXPECT_GT(refused, 10000);
  EXPECT_GT(form_checked, 0);
}

}  // namespace
}  // namespace rmc::lab
