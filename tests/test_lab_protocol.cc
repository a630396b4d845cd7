// The A465 / C500C protocol byte for byte (daemon/include/rmc/lab/a465_protocol.h, docs/a465-protocol.md): what the
// host writes for each command, how every reply (clean, with noise, split, cut off, an error) reads, and what the
// emulator prints. The expected bytes are written out literally, so a change of the protocol shows here.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "rmc/lab/a465_protocol.h"

namespace rmc::lab::a465 {
namespace {

constexpr double kPi = 3.14159265358979323846;

// ---- Commands --------------------------------------------------------------------------------------------------

TEST(LabProtocolCommands, BytesOfEveryCommand) {
  EXPECT_EQ(WhereCommand(Where::kCommanded), "w0\r");
  EXPECT_EQ(WhereCommand(Where::kActual), "w2\r");
  EXPECT_EQ(WhereCommand(Where::kEndPoint), "w4\r");
  EXPECT_EQ(HereCommand(), "here\r");
  EXPECT_EQ(StoreHereCommand("rmc_p"), "here rmc_p\r");
  EXPECT_EQ(JointCommand(2, -0.5), "joint 2,-0.5000\r");
  EXPECT_EQ(JointCommand(6, 123.456789), "joint 6,123.4568\r");
  EXPECT_EQ(ShiftCommand("p", WireLocation{1.0, 0.0, -2.5, 0.00004, -0.00006, 90.0}),
            "wshift p,1.0000,0.0000,-2.5000,0.0000,-0.0001,90.0000\r");
  EXPECT_EQ(MoveCommand("p"), "move p\r");
  EXPECT_EQ(StraightMoveCommand("p"), "moves p\r");
  EXPECT_EQ(SpeedQueryCommand(), "speed\r");
  EXPECT_EQ(SpeedCommand(30), "speed 30\r");
  EXPECT_EQ(ReadyCommand(), "ready\r");
  EXPECT_EQ(OnlineCommand(true), "online on\r");
  EXPECT_EQ(OnlineCommand(false), "online off\r");
  EXPECT_EQ(VersionCommand(), "robotver\r");
  EXPECT_EQ(StartAshCommand("test"), "ash test\r");
  EXPECT_EQ(WakeCommand(), "\r");
  EXPECT_EQ(HaltCommand(), "halt\r");
  EXPECT_EQ(AnswerExitQuestion(false), "n\r");
  EXPECT_EQ(AshPrompt("test"), "test> ");
}

TEST(LabProtocolCommands, NumbersThatRoundToZeroHaveNoSign) {
  EXPECT_EQ(JointCommand(1, -0.00004), "joint 1,0.0000\r");
  EXPECT_EQ(JointCommand(1, -0.0), "joint 1,0.0000\r");
  EXPECT_EQ(JointCommand(1, -0.00005000001), "joint 1,-0.0001\r");
}

// The overflow: std::to_chars of 1e300 with four decimals does not fit any buffer; nothing must be built.
TEST(LabProtocolCommands, NumbersThatCannotBeWrittenBuildNoCommand) {
  for (double bad : {1e300, -1e300, 1e308, 1.2e19, 10000.0, -9999.99996, std::nan(""), HUGE_VAL, -HUGE_VAL}) {
    EXPECT_FALSE(FormatWireNumber(bad).has_value()) << bad;
    EXPECT_FALSE(JointCommand(1, bad).has_value()) << bad;
    EXPECT_FALSE(ShiftCommand("p", WireLocation{bad, 0, 0, 0, 0, 0}).has_value()) << bad;
  }
  EXPECT_EQ(FormatWireNumber(9999.9999), "9999.9999");
  EXPECT_EQ(FormatWireNumber(-9999.99994), "-9999.9999");
  EXPECT_FALSE(JointCommand(0, 1.0).has_value());
  EXPECT_FALSE(JointCommand(7, 1.0).has_value());
  EXPECT_FALSE(ShiftCommand("p q", WireLocation{}).has_value());
}

TEST(LabProtocolCommands, TheLastGateTakesOnlyTheGrammar) {
  std::string problem;
  for (const std::string& good :
       {std::string("w0\r"), std::string("w4\r"), std::string("\r"), std::string("halt\r"), std::string("joint 6,-359.9999\r"),
        std::string("wshift rmc_p,1.0000,0.0000,-2.5000,0.0000,-0.0001,90.0000\r"), std::string("moves rmc_p\r"),
        std::string("speed 100\r"), std::string("online off\r"), std::string("ash test\r"), std::string("n\r")}) {
    EXPECT_TRUE(CheckCommandLine(good, &problem)) << good << ": " << problem;
  }
  // The stack bytes after "joint 6,", a number of another form, a joint 7, a line without its CR, two
  // commands in one write, a byte that is not printable, an unknown verb.
  const std::string stack = std::string("joint 6,") + std::string("\x90\x11\x7f\x01", 4) + "\r";
  for (const std::string& bad :
       {stack, std::string("joint 1,57295.7795\r"), std::string("joint 1,1e300\r"), std::string("joint 2,-0.5\r"),
        std::string("joint 7,1.0000\r"), std::string("joint 1,1.0000"), std::string("w2\rw4\r"),
        std::string("joint 1,-99990.0000\r"), std::string("speed 0\r"), std::string("speed 101\r"),
        std::string("jmove p\r"), std::string("wshift rmc_p,1.0000\r"), std::string("here p q\r"),
        std::string("joint 1,1.0000\n"), std::string("")}) {
    EXPECT_FALSE(CheckCommandLine(bad, &problem)) << bad;
  }
}

TEST(LabProtocolCommands, VariableNames) {
  EXPECT_TRUE(IsValidVariableName("rmc_p"));
  EXPECT_TRUE(IsValidVariableName("P2"));
  EXPECT_FALSE(IsValidVariableName(""));
  EXPECT_FALSE(IsValidVariableName("2p"));
  EXPECT_FALSE(IsValidVariableName("p q"));
  EXPECT_FALSE(IsValidVariableName("p,1"));
  EXPECT_FALSE(IsValidVariableName(std::string(32, 'a')));
}

// ---- Reading the line ------------------------------------------------------------------------------------------

TEST(LabProtocolReader, LinesAndPromptInPieces) {
  ReplyReader reader(AshPrompt("test"));
  // CR LF split between two reads, the prompt arriving byte by byte.
  reader.Feed("w2\r");
  reader.Feed("\nActual location: {1.0");
  reader.Feed("000}\r\n\r\nte");
  EXPECT_EQ(reader.prompt(), PromptKind::kNone);
  reader.Feed("st>");
  EXPECT_EQ(reader.prompt(), PromptKind::kNone);
  reader.Feed(" ");
  EXPECT_EQ(reader.prompt(), PromptKind::kAsh);
  EXPECT_EQ(reader.lines(), (std::vector<std::string>{"w2", "Actual location: {1.0000}"}));
  EXPECT_EQ(reader.partial_line(), "test> ");
  EXPECT_EQ(reader.noise_bytes(), 0u);
}

TEST(LabProtocolReader, LoneCarriageReturnsAndLineFeedsEndLines) {
  ReplyReader reader("test> ");
  reader.Feed("a\rb\nc\n\rd\r\ntest> ");
  EXPECT_EQ(reader.lines(), (std::vector<std::string>{"a", "b", "c", "d"}));
  EXPECT_EQ(reader.prompt(), PromptKind::kAsh);
}

TEST(LabProtocolReader, NoiseBytesAreCountedAndMakeTheReplyUnclean) {
  ReplyReader reader("test> ");
  const char raw[] = "\x01\xff" "spe\x80" "ed\r\n\x00\x1b" "Speed: 5\x7f" "0\r\n\x90test> ";
  reader.Feed(std::string(raw, sizeof(raw) - 1));
  EXPECT_EQ(reader.noise_bytes(), 7u);
  EXPECT_FALSE(reader.clean());
  EXPECT_EQ(reader.prompt(), PromptKind::kAsh);
  // The case: a noise byte inside "10.0000" would make it 100000 if dropped; the reply is not clean.
  ReplyReader number("test> ");
  number.Feed(std::string("End point joints: #{10\x01.0000, 0.0000, 0.0000, 0.0000, 0.0000, 0.0000}\r\ntest> "));
  EXPECT_FALSE(number.clean());
  ReplyReader text("test> ");
  text.Feed("Speed: 50\r\ntest> ");
  EXPECT_TRUE(text.clean());
}

TEST(LabProtocolReader, MemoryIsBoundedUnderAnEndlessLine) {
  ReplyReader reader("test> ");
  const std::string block(1000, 'x');
  for (int i = 0; i < 1000; ++i) reader.Feed(block);  // 1 MB without a line end
  EXPECT_LE(reader.partial_line().size(), ReplyReader::kMaxLineBytes);
  EXPECT_GE(reader.overflow_bytes(), 1000u * 1000u - ReplyReader::kMaxLineBytes);
  EXPECT_FALSE(reader.clean());
  for (int i = 0; i < 1000; ++i) reader.Feed("a line\r\n");
  EXPECT_EQ(reader.lines().size(), ReplyReader::kMaxLines);
  // A prompt still ends it.
  reader.Feed("test> ");
  EXPECT_EQ(reader.prompt(), PromptKind::kAsh);
}

TEST(LabProtocolReader, OtherPromptsAndPromptsThatAreNotAtTheEnd) {
  ReplyReader reader("test> ");
  reader.Feed("$ ");
  EXPECT_EQ(reader.prompt(), PromptKind::kCros);
  reader.Clear();
  reader.Feed("Exit ash? (y/n) ");
  EXPECT_EQ(reader.prompt(), PromptKind::kExitQuestion);
  reader.Clear();
  // Printable noise before the prompt on its line does not hide it; anything after it does.
  reader.Feed("x#test> ");
  EXPECT_EQ(reader.prompt(), PromptKind::kAsh);
  reader.Feed("q");
  EXPECT_EQ(reader.prompt(), PromptKind::kNone);
}

// ---- Replies ---------------------------------------------------------------------------------------------------

TEST(LabProtocolReplies, EchoIsRecognisedAndRemoved) {
  const Reply with_echo = ParseReply("speed\r", {"speed", "Speed: 30"});
  EXPECT_TRUE(with_echo.echo_seen);
  EXPECT_EQ(with_echo.body, (std::vector<std::string>{"Speed: 30"}));
  const Reply without_echo = ParseReply("speed\r", {"Speed: 30"});
  EXPECT_FALSE(without_echo.echo_seen);
  EXPECT_EQ(without_echo.body, (std::vector<std::string>{"Speed: 30"}));
  // The echo is the whole line: printable noise before it makes it no echo.
  const Reply noisy = ParseReply("w2", {"#%w2", "x"});
  EXPECT_FALSE(noisy.echo_seen);
  EXPECT_FALSE(ParseReply("", {"x"}).echo_seen);
  // The end of an earlier reply that came late, before this one's echo, is dropped.
  const Reply late = ParseReply("speed\r", {"Actual joints: #{1, 2, 3, 4, 5, 6}", "speed", "Speed: 30"});
  EXPECT_TRUE(late.echo_seen);
  EXPECT_EQ(late.stale_lines, 1);
  EXPECT_EQ(late.body, (std::vector<std::string>{"Speed: 30"}));
  EXPECT_EQ(FindEcho("speed\r", {"Actual joints: #{1, 2, 3, 4, 5, 6}", "speed", "Speed: 30"}), 1);
  EXPECT_EQ(FindEcho("w2\r", {"speed", "Speed: 30"}), -1);
  EXPECT_EQ(FindEcho("\r", {""}), -1);
}

TEST(LabProtocolReplies, ExceptionWithModuleLine) {
  // As the controller printed it (crs-c500c-utils, tests/logi.txt).
  const Reply reply = ParseReply("moves p", {"moves p", "Process 193: exception raised (code = 'Arm power is OFF')",
                                             "  in module './getrotspd' at getrotspd.r3:65"});
  ASSERT_TRUE(reply.error.has_value());
  EXPECT_EQ(reply.error->kind, ErrorKind::kArmPowerOff);
  EXPECT_EQ(reply.error->code, "Arm power is OFF");
  EXPECT_EQ(reply.error->line, "Process 193: exception raised (code = 'Arm power is OFF')");
  EXPECT_TRUE(reply.body.empty());
  EXPECT_EQ(reply.problem, "");
  // An error among other lines, and two errors, do not read.
  EXPECT_NE(ParseReply("w2", {"w2", "Process 1: exception raised (code = 'Arm power is OFF')", "Speed: 30"}).problem,
            "");
  EXPECT_NE(ParseReply("w2", {"w2", "Process 1: exception raised (code = 'A')",
                              "Process 1: exception raised (code = 'B')"})
                .problem,
            "");
}

TEST(LabProtocolReplies, EveryDocumentedErrorIsClassified) {
  struct Case {
    std::string code;
    ErrorKind kind;
    int joint;
  };
  const Case cases[] = {{"Joint 2 limit exceeded", ErrorKind::kJointLimit, 2},
                        {"joint 6 limit exceeded", ErrorKind::kJointLimit, 6},
                        {"Joint 7 limit exceeded", ErrorKind::kOther, 0},
                        {"Location out of reach", ErrorKind::kOutOfReach, 0},
                        {"Not homed or not calibrated", ErrorKind::kNotHomed, 0},
                        {"Arm power is OFF", ErrorKind::kArmPowerOff, 0},
                        {"Straight-line moves are possible only in online mode", ErrorKind::kNotOnline, 0},
                        {"Location variable not found", ErrorKind::kUnknownVariable, 0},
                        {"Invalid arguments", ErrorKind::kBadArguments, 0},
                        {"Gripper jammed", ErrorKind::kOther, 0}};
  for (const Case& c : cases) {
    const std::optional<ControllerError> error =
        ParseErrorLine("Process 3: exception raised (code = '" + c.code + "')");
    ASSERT_TRUE(error.has_value()) << c.code;
    EXPECT_EQ(error->kind, c.kind) << c.code;
    EXPECT_EQ(error->joint, c.joint) << c.code;
    EXPECT_EQ(error->code, c.code);
  }
}

TEST(LabProtocolReplies, CutOffExceptionAndUnknownCommand) {
  // A cut-off error line is a line of no grammar (the session refuses the reply and checks what happened).
  EXPECT_FALSE(ParseErrorLine("Process 3: exception raised (code = 'Arm po").has_value());
  EXPECT_FALSE(ParseErrorLine("Process x: exception raised (code = 'Arm power is OFF')").has_value());
  const std::optional<ControllerError> unknown = ParseErrorLine("ash: Unknown command 'jmove'");
  ASSERT_TRUE(unknown.has_value());
  EXPECT_EQ(unknown->kind, ErrorKind::kUnknownCommand);
  EXPECT_EQ(unknown->code, "Unknown command 'jmove'");
  EXPECT_FALSE(ParseErrorLine("Speed: 30").has_value());
}

TEST(LabProtocolReplies, WhereReadsWorldAndJoints) {
  const Reply reply = ParseReply("w2", {"w2", "Actual location: {350.0000, -1.5000, 660.4000, 12.5000, 90.0000, "
                                              "-180.0000, 0.0000, 0.0000}",
                                        "Actual joints: #{0.0000, 90.0000, -90.0000, 1.2345, -0.0001, 175.0000}"});
  std::string problem;
  const std::optional<WhereReading> reading = ParseWhere(Where::kActual, reply, &problem);
  ASSERT_TRUE(reading.has_value()) << problem;
  EXPECT_EQ(reading->world.x_mm, 350.0);
  EXPECT_EQ(reading->world.y_mm, -1.5);
  EXPECT_EQ(reading->world.z_mm, 660.4);
  EXPECT_EQ(reading->world.yaw_deg, 12.5);
  EXPECT_EQ(reading->world.pitch_deg, 90.0);
  EXPECT_EQ(reading->world.roll_deg, -180.0);
  EXPECT_EQ(reading->joints_deg, (WireJointsDeg{0.0, 90.0, -90.0, 1.2345, -0.0001, 175.0}));
  // Six significant digits (tests/logi.txt) and six world numbers read too.
  Reply short_form;
  short_form.body = {"Commanded location: {1, 2, 3, 4, 5, 6}", "Commanded joints: #{123.456, 2, -3.5, 4, 5, 6}"};
  const std::optional<WhereReading> other = ParseWhere(Where::kCommanded, short_form, &problem);
  ASSERT_TRUE(other.has_value()) << problem;
  EXPECT_EQ(other->joints_deg, (WireJointsDeg{123.456, 2.0, -3.5, 4.0, 5.0, 6.0}));
}

// A reply counts only when every line is exactly of its grammar: nothing is ignored, edited or guessed.
TEST(LabProtocolReplies, WhereRepliesOutsideTheGrammarAreRefused) {
  const std::string world = "End point location: {1.0000, 2.0000, 3.0000, 4.0000, 5.0000, 6.0000, 0.0000, 0.0000}";
  const std::string joints = "End point joints: #{10.0000, 0.0000, 0.0000, 0.0000, 0.0000, 0.0000}";
  const std::vector<std::vector<std::string>> bad_bodies = {
      {world},
      {joints},
      {},
      {"Press the PAUSE/CONTINUE button to gain robot point of control.", world, joints},
      {world, joints, "extra"},
      {"Actual location: {1, 2, 3, 4, 5, 6}", joints},  // another position's label
      {world, "End point joints: #{1e308, 0, 0, 0, 0, 0}"},
      {world, "End point joints: #{1.2e19, 0, 0, 0, 0, 0}"},
      {world, "End point joints: #{12345678901234567168.0000, 0, 0, 0, 0, 0}"},
      {world, "End point joints: #{nan, 0, 0, 0, 0, 0}"},
      {world, "End point joints: #{10.0000, 0.0000, 0.0000, 0.0000, 0.0000}"},
      {world, "End point joints: #{10.0000, 0.0000, 0.0000, 0.0000, 0.0000, 0.0000"},
      {world, "End point joints: #{10.0000, 0.0000, 0.0000, 0.0000, 0.0000, 0.0000} "},
      {world, "End point joints: #{10.0000,, 0.0000, 0.0000, 0.0000, 0.0000}"},
      {world, "End point joints: {10.0000, 0.0000, 0.0000, 0.0000, 0.0000, 0.0000}"},
      {world, "End point joints: #{1 0.0000, 0.0000, 0.0000, 0.0000, 0.0000, 0.0000}"},
  };
  for (const std::vector<std::string>& body : bad_bodies) {
    Reply reply;
    reply.body = body;
    std::string problem;
    EXPECT_FALSE(ParseWhere(Where::kEndPoint, reply, &problem).has_value()) << (body.empty() ? "" : body.back());
    EXPECT_NE(problem, "");
  }
  Reply good;
  good.body = {world, joints};
  std::string problem;
  EXPECT_TRUE(ParseWhere(Where::kEndPoint, good, &problem).has_value()) << problem;
}

TEST(LabProtocolReplies, Speed) {
  std::string problem;
  Reply reply;
  reply.body = {"Speed: 30"};
  EXPECT_EQ(ParseSpeed(reply, &problem), 30);
  for (const char* bad : {"speed = 100%", "Speed: 0", "Speed: 3x", "Velocity 3", "Speed: 030", "Speed: 101"}) {
    reply.body = {bad};
    EXPECT_FALSE(ParseSpeed(reply, &problem).has_value()) << bad;
  }
  reply.body = {"Speed: 30", "Speed: 40"};
  EXPECT_FALSE(ParseSpeed(reply, &problem).has_value());
}

TEST(LabProtocolReplies, SilentCommandsWithUnexpectedText) {
  std::string problem;
  EXPECT_TRUE(ParseSilent(ParseReply("ready", {"ready"}), &problem));
  EXPECT_FALSE(ParseSilent(ParseReply("ready", {"ready", "Homing...", "done"}), &problem));
  EXPECT_EQ(problem, "unexpected reply 'Homing...' and 1 more line(s)");
}

// ---- The controller's side -------------------------------------------------------------------------------------

TEST(LabProtocolController, BytesOfEveryReply) {
  const WhereReading reading{WireLocation{350.0, -1.5, 660.4, 12.5, 90.0, -180.0},
                             WireJointsDeg{0.0, 90.0, -90.0, 1.23456, -0.00001, 175.0}};
  EXPECT_EQ(FormatWhereReply(Where::kActual, reading),
            "Actual location: {350.0000, -1.5000, 660.4000, 12.5000, 90.0000, -180.0000, 0.0000, 0.0000}\r\n"
            "Actual joints: #{0.0000, 90.0000, -90.0000, 1.2346, 0.0000, 175.0000}\r\n");
  EXPECT_EQ(FormatWhereReply(Where::kCommanded, reading).substr(0, 20), "Commanded location: ");
  EXPECT_EQ(FormatWhereReply(Where::kEndPoint, reading).substr(0, 20), "End point location: ");
  EXPECT_EQ(FormatHereReply(reading.world),
            "Current location: {350.0000, -1.5000, 660.4000, 12.5000, 90.0000, -180.0000, 0.0000, 0.0000}\r\n");
  EXPECT_EQ(FormatSpeedReply(30), "Speed: 30\r\n");
  EXPECT_EQ(FormatErrorReply(31, ErrorCode(ErrorKind::kJointLimit, 2)),
            "Process 31: exception raised (code = 'Joint 2 limit exceeded')\r\n");
  EXPECT_EQ(FormatUnknownCommandReply("jmove"), "ash: Unknown command 'jmove'\r\n");
}

TEST(LabProtocolController, WhatTheControllerPrintsTheHostReads) {
  const WhereReading sent{WireLocation{-12.34567, 0.0, 1041.4, -179.99999, 0.5, 33.0},
                          WireJointsDeg{-174.9999, 89.5, -0.25, 10.0, -105.0, 180.0}};
  ReplyReader reader("test> ");
  reader.Feed("w4\r\n" + FormatWhereReply(Where::kEndPoint, sent) + "test> ");
  ASSERT_EQ(reader.prompt(), PromptKind::kAsh);
  std::string problem;
  const std::optional<WhereReading> read =
      ParseWhere(Where::kEndPoint, ParseReply(WhereCommand(Where::kEndPoint), reader.lines()), &problem);
  ASSERT_TRUE(read.has_value()) << problem;
  EXPECT_EQ(read->world.x_mm, -12.3457);  // four decimals on the wire
  EXPECT_EQ(read->world.yaw_deg, -180.0);
  EXPECT_EQ(read->joints_deg, sent.joints_deg);
}

TEST(LabProtocolController, CommandLinesSplitAsTheControllerReadsThem) {
  CommandLine line = SplitCommandLine("joint 2,-0.5");
  EXPECT_EQ(line.verb, "joint");
  EXPECT_EQ(line.arguments, (std::vector<std::string>{"2", "-0.5"}));
  line = SplitCommandLine("  wshift p, 1,2 ,3,4,5,6 ");
  EXPECT_EQ(line.verb, "wshift");
  EXPECT_EQ(line.arguments, (std::vector<std::string>{"p", "1", "2", "3", "4", "5", "6"}));
  EXPECT_EQ(SplitCommandLine("").verb, "");
}

TEST(LabProtocolController, WireNumbers) {
  EXPECT_EQ(ParseWireNumber("1.5"), 1.5);
  EXPECT_EQ(ParseWireNumber("+1.5"), 1.5);
  EXPECT_EQ(ParseWireNumber("-0.002"), -0.002);
  EXPECT_EQ(ParseWireNumber("9999999.9999999"), 9999999.9999999);
  for (const char* bad : {"", "1.5x", "nan", "inf", "0x10", "1,5", "--1", " 1", "-2e-3", "1e308", "1.2e19",
                          "12345678901234567168.0000", "10000000", "1.", ".5", "+", "-"}) {
    EXPECT_FALSE(ParseWireNumber(bad).has_value()) << bad;
  }
}

// ---- Units -----------------------------------------------------------------------------------------------------

TEST(LabProtocolUnits, JointConvention) {
  JointConvention convention;
  convention.sign = {1, -1, 1, 1, -1, 1};
  convention.offset_rad = {0, kPi / 2, 0, 0, 0, -0.1};
  const JointVector model = convention.ToModel(WireJointsDeg{90, 90, 0, 0, 45, 0});
  EXPECT_NEAR(model[0], kPi / 2, 1e-15);
  EXPECT_NEAR(model[1], 0.0, 1e-15);  // -90 deg + 90 deg
  EXPECT_NEAR(model[4], -kPi / 4, 1e-15);
  EXPECT_NEAR(model[5], -0.1, 1e-15);
  const WireJointsDeg back = convention.ToWire(model);
  EXPECT_NEAR(back[1], 90.0, 1e-12);
  EXPECT_NEAR(back[4], 45.0, 1e-12);
  EXPECT_NEAR(convention.IncrementToWireDeg(1, kPi / 180), -1.0, 1e-12);
  EXPECT_EQ(convention.Check(), "");
  convention.sign[3] = 0.5;
  EXPECT_EQ(convention.Check(), "joint 4: sign must be +1 or -1");
}

TEST(LabProtocolUnits, LocationsInMillimetresAndDegrees) {
  const RigidTransformParameters si = ToSi(WireLocation{1000.0, -250.0, 1.0, 90.0, -45.0, 180.0});
  EXPECT_DOUBLE_EQ(si.x, 1.0);
  EXPECT_DOUBLE_EQ(si.y, -0.25);
  EXPECT_DOUBLE_EQ(si.z, 0.001);
  EXPECT_DOUBLE_EQ(si.yaw, kPi / 2);
  EXPECT_DOUBLE_EQ(si.pitch, -kPi / 4);
  EXPECT_DOUBLE_EQ(si.roll, kPi);
  const WireLocation wire = ToWire(si);
  EXPECT_DOUBLE_EQ(wire.y_mm, -250.0);
  EXPECT_DOUBLE_EQ(wire.pitch_deg, -45.0);
}

}  // namespace
}  // namespace rmc::lab::a465
