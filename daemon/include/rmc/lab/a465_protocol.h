// The C500C controller's application shell (ash) as rmc speaks it over the serial line: every byte the host
// sends and every reply it understands, in one place, so that the protocol can be corrected against a real
// controller without touching the session, the bridge or the emulator. docs/a465-protocol.md says which parts come
// from public sources and which are assumptions.
//
// Pure text in, text out; no I/O. Units on the wire are the controller's: mm and deg, labelled in every name.
// Both sides live here: the host's commands and reply parsers, and the controller's reply formats, which the
// emulator (c500c_emulator.h) prints, so the two cannot drift apart; the tests pin both to literal bytes.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "rmc/core/inverse_kinematics.h"
#include "rmc/core/robot_model.h"

namespace rmc::lab::a465 {

inline constexpr int kNumJoints = 6;

// ---- Framing -------------------------------------------------------------------------------------------------

// What ends a command the host sends (a carriage return, as typed at a terminal).
inline constexpr std::string_view kCommandEnd = "\r";
// What ends a line the controller prints.
inline constexpr std::string_view kLineEnd = "\r\n";
// The CROS system shell's prompt, before an application shell is started.
inline constexpr std::string_view kCrosPrompt = "$ ";
// ash's question after "exit".
inline constexpr std::string_view kExitQuestionText = "Exit ash? (y/n) ";

// The prompt of the application shell started as "ash APP" (assumed "APP> ").
std::string AshPrompt(const std::string& app);

// ---- Values on the wire ----------------------------------------------------------------------------------------

// A location of the tool in the controller's world frame as the controller writes it: mm, and deg for yaw about z,
// then pitch about the new y, then roll about the new x (the rotation Rz(yaw) Ry(pitch) Rx(roll)).
struct WireLocation {
  double x_mm = 0.0, y_mm = 0.0, z_mm = 0.0;
  double yaw_deg = 0.0, pitch_deg = 0.0, roll_deg = 0.0;
};

using WireJointsDeg = std::array<double, kNumJoints>;

// Between the controller's joint angles (deg on the wire) and the robot model's (rad):
//   model_rad = sign * wire_deg * pi / 180 + offset_rad.
// Identity until checked against a real A465 (the robot file's joint zeros and signs are RoboDK's).
struct JointConvention {
  std::array<double, kNumJoints> sign{1, 1, 1, 1, 1, 1};  // +1 or -1
  std::array<double, kNumJoints> offset_rad{};

  JointVector ToModel(const WireJointsDeg& wire) const;
  WireJointsDeg ToWire(const JointVector& model_rad) const;
  // A joint increment: only the sign applies.
  double IncrementToWireDeg(int joint_index, double delta_rad) const;
  // Empty when every sign is +-1 and every offset finite; otherwise what is wrong.
  std::string Check() const;
};

// Between a wire location and rmc's six numbers (m, rad), same rotation order.
RigidTransformParameters ToSi(const WireLocation& location);
WireLocation ToWire(const RigidTransformParameters& location_si);

// ---- Commands (host -> controller) -----------------------------------------------------------------------------
// Each returns the complete bytes to write, kCommandEnd included. Numbers are written with four decimals (0.1 um,
// 1e-4 deg), independent of the locale, never as "-0.0000". A command with a number returns nullopt when the
// number cannot be written within the wire's grammar (not finite, or |value| >= kMaxWireMagnitude): nothing that
// cannot be read back exactly is ever built.

// The largest magnitude a number rmc writes may have (mm or deg): four integer digits, which holds every joint angle
// and every location of the A465's 0.7 m reach in mm.
inline constexpr double kMaxWireMagnitude = 10000.0;
// "12.3450", "-0.0001"; nullopt when not finite or |value| rounds to kMaxWireMagnitude or more.
std::optional<std::string> FormatWireNumber(double value);

// ash's "where" commands (wcmd, wact, wend): commanded position, actual position, end point of the motion.
enum class Where { kCommanded, kActual, kEndPoint };
const char* WhereName(Where where);  // "w0", "w2", "w4"

std::string WhereCommand(Where where);                   // "w2\r"
std::string HereCommand();                               // "here\r": print the current location
std::string StoreHereCommand(const std::string& name);   // "here p\r": store it in location variable p
// Relative joint move of joint `joint` (1-based) by delta_deg: "joint 2,-0.5000\r"; nullopt for a joint outside 1-6
// or a number FormatWireNumber refuses.
std::optional<std::string> JointCommand(int joint, double delta_deg);
// Shift location variable `name` in world coordinates: "wshift p,dx,dy,dz,dyaw,dpitch,droll\r"; nullopt for a bad
// name or a number FormatWireNumber refuses.
std::optional<std::string> ShiftCommand(const std::string& name, const WireLocation& delta);
std::string MoveCommand(const std::string& name);          // "move p\r": joint-interpolated
std::string StraightMoveCommand(const std::string& name);  // "moves p\r": straight line
std::string SpeedQueryCommand();                           // "speed\r"
std::string SpeedCommand(int percent);                     // "speed 30\r"
std::string ReadyCommand();                                // "ready\r"
std::string OnlineCommand(bool on);                        // "online on\r"
std::string VersionCommand();                              // "robotver\r"
std::string StartAshCommand(const std::string& app);       // "ash test\r", at the CROS prompt
std::string WakeCommand();                                 // "\r": an empty line; the shell answers with a prompt
std::string HaltCommand();                                 // "halt\r": stop the motion under way (assumed)
std::string AnswerExitQuestion(bool yes);                  // "y\r" / "n\r" at the exit question

// The last gate before any byte goes to the controller: true when `bytes` is one command of the grammar above,
// printable ASCII ending in one kCommandEnd, with every number in the wire's fixed four-decimal form and within
// kMaxWireMagnitude (joint numbers 1-6, speeds 1-100, variable names as IsValidVariableName). Anything else sets
// *problem; the session then writes nothing (docs/a465-protocol.md, "Safety").
bool CheckCommandLine(std::string_view bytes, std::string* problem);

// True when `name` can be an ash location variable: a letter, then letters, digits or '_', at most 31.
bool IsValidVariableName(const std::string& name);

// ---- Reading the line ------------------------------------------------------------------------------------------

enum class PromptKind { kNone, kAsh, kCros, kExitQuestion };

// Collects the bytes the controller sends, until a prompt. It splits lines at CR, LF or CR LF (also when a CR LF is
// split between two reads), drops empty lines, and recognises a prompt at the end of the unfinished last line.
// A byte other than printable ASCII, tab, CR and LF is never part of a line: it is counted, and the reply is then not
// clean, which the session treats as a reply it cannot read (it never reads a line with a byte taken out). Memory is
// bounded: a line longer than kMaxLineBytes and lines beyond kMaxLines are dropped and counted (not clean either).
class ReplyReader {
 public:
  static constexpr std::size_t kMaxLineBytes = 4096;
  static constexpr std::size_t kMaxLines = 64;

  explicit ReplyReader(std::string ash_prompt);

  void Feed(std::string_view bytes);
  // The prompt that ends what was fed so far, kNone while the reply is incomplete.
  PromptKind prompt() const;
  // Complete lines received so far (the prompt line excluded).
  const std::vector<std::string>& lines() const { return lines_; }
  // How many bytes were not text (control or 8-bit bytes).
  std::size_t noise_bytes() const { return noise_bytes_; }
  // How many bytes were dropped for a line too long or too many lines.
  std::size_t overflow_bytes() const { return overflow_bytes_; }
  // Nothing was dropped: every byte fed is in lines() or partial_line().
  bool clean() const { return noise_bytes_ == 0 && overflow_bytes_ == 0; }
  // Text of the unfinished last line (the prompt, when complete).
  const std::string& partial_line() const { return partial_; }
  void Clear();

 private:
  std::string ash_prompt_;
  std::vector<std::string> lines_;
  std::string partial_;
  bool last_was_cr_ = false;
  std::size_t noise_bytes_ = 0;
  std::size_t overflow_bytes_ = 0;
};

// ---- Replies (controller -> host) ------------------------------------------------------------------------------

enum class ErrorKind {
  kJointLimit,      // "Joint N limit exceeded" (kinematics error 001)
  kOutOfReach,      // "Location out of reach" (003)
  kNotHomed,        // "Not homed or not calibrated" (005)
  kArmPowerOff,     // "Arm power is OFF" (007)
  kNotOnline,       // "Straight-line moves are possible only in online mode" (043)
  kUnknownVariable, // "Location variable not found" (assumed text)
  kUnknownCommand,  // ash does not know the command (assumed text)
  kBadArguments,    // ash could not read the arguments (assumed text)
  kOther,           // any other exception
};
const char* ErrorKindName(ErrorKind kind);

struct ControllerError {
  ErrorKind kind = ErrorKind::kOther;
  std::string code;  // the text between the quotes of "code = '...'", or the unknown-command line
  int joint = 0;     // kJointLimit: the joint, 1-based
  std::string line;  // the whole line as received, for logs
};

// One reply: the lines between the command and the prompt, split into what they are.
struct Reply {
  bool echo_seen = false;          // a line was the command itself (the controller echoes what it reads)
  int stale_lines = 0;             // lines before the echo: the end of an earlier reply that came late, dropped
  std::vector<std::string> body;   // the lines after the echo (all lines when there is none), the error line and
                                   // its "in module" line excluded
  std::optional<ControllerError> error;
  // Not empty when the lines do not fit a reply's grammar (an error line among other lines, two error lines, a
  // cut-off error line, an "in module" line without an error): the session does not read such a reply.
  std::string problem;
};

// `command` as sent, with or without kCommandEnd. The echo is the first line that is exactly the command's text;
// a missing echo is not an error.
Reply ParseReply(std::string_view command, const std::vector<std::string>& lines);
// Index of the echo of `command` in `lines` as ParseReply finds it, or -1 (also for an empty command).
int FindEcho(std::string_view command, const std::vector<std::string>& lines);

// "Process 12: exception raised (code = 'Arm power is OFF')" and ash's unknown-command line
// "ash: Unknown command 'VERB'", each as a whole line; nullopt otherwise (a cut-off line included).
std::optional<ControllerError> ParseErrorLine(std::string_view line);

// What the "where" commands report: the tool's world location and the joint angles.
struct WhereReading {
  WireLocation world;
  WireJointsDeg joints_deg{};
};

// Typed readings of a reply's body; nullopt with *problem saying what is wrong (quoting the offending line). Each
// takes only a body whose every line is exactly of its grammar (docs/a465-protocol.md): "w2" two lines,
// "<Label> location: {x, y, z, yaw, pitch, roll[, e1, e2]}" and "<Label> joints: #{j1, ..., j6[, e1, e2]}", with
// the label of the position asked (`where`); "here" one line "Current location: {...}"; "speed" one line
// "Speed: N". Numbers as ParseWireNumber reads them.
std::optional<WhereReading> ParseWhere(Where where, const Reply& reply, std::string* problem);
std::optional<WireLocation> ParseHere(const Reply& reply, std::string* problem);
std::optional<int> ParseSpeed(const Reply& reply, std::string* problem);
// Commands that print nothing on success (joint, move, moves, here p, wshift, speed N, ready, online): a body
// with anything in it is a reply rmc does not understand.
bool ParseSilent(const Reply& reply, std::string* problem);

// ---- The controller's side (what the emulator prints) ----------------------------------------------------------
// Lines end in kLineEnd. Numbers with four decimals, like the host's.

// The code text of an error kind ("Joint 2 limit exceeded"); `joint` only for kJointLimit. kOther: "Error".
std::string ErrorCode(ErrorKind kind, int joint = 0);
// "Process 12: exception raised (code = 'CODE')\r\n"
std::string FormatErrorReply(int process, const std::string& code);
// What ash prints for a command it does not know.
std::string FormatUnknownCommandReply(const std::string& verb);
// "w2" and friends: two lines, the world location "{x, y, z, yaw, pitch, roll, 0.000, 0.000}" and the joint
// angles "#{j1, ..., j6}", each after a label naming the position.
std::string FormatWhereReply(Where where, const WhereReading& reading);
// "here": the world location.
std::string FormatHereReply(const WireLocation& location);
std::string FormatSpeedReply(int percent);  // "Speed: 30\r\n"
std::string FormatVersionReply();           // what "robotver" prints

// A command line as the controller reads it: "joint 2,-0.5" is verb "joint" and arguments {"2", "-0.5"};
// arguments are separated by commas and/or blanks.
struct CommandLine {
  std::string verb;
  std::vector<std::string> arguments;
};
CommandLine SplitCommandLine(std::string_view line);

// A decimal number as written on the wire: an optional sign, 1 to 7 digits, optionally a point and 1 to 7 digits;
// no exponent, no blanks. nullopt for anything else (so at most 9999999.9999999 in magnitude).
std::optional<double> ParseWireNumber(std::string_view text);

}  // namespace rmc::lab::a465
