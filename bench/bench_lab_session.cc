// The A465 protocol and the controller session against the C500C emulator on a pseudo-terminal, one core: what one
// exchange costs on the host (a pseudo-terminal has no baud rate; docs/a465-protocol.md adds the line's own time at
// 57600 bd). Results and the command that produced them: docs/a465-protocol.md.
#include <chrono>
#include <memory>
#include <string>

#include <benchmark/benchmark.h>

#include "rmc/core/robot_file.h"
#include "rmc/lab/a465_protocol.h"
#include "rmc/lab/c500c_emulator.h"
#include "rmc/lab/controller_session.h"
#include "rmc/lab/emulated_arm.h"
#include "rmc/lab/lcm_decode.h"
#include "rmc_lcm/joint_state_t.hpp"

namespace rmc::lab {
namespace {

const JointVector kStart{0.2, -0.4, 0.9, 0.3, 0.8, -0.5};

// Reading and parsing one "w2" reply, as the host does it, without I/O.
void BM_ParseWhereReply(benchmark::State& state) {
  const a465::WhereReading reading{a465::WireLocation{350.1234, -1.5, 660.4, 12.5, 90.0, -180.0},
                                   a465::WireJointsDeg{11.4592, -22.9183, 51.5662, 17.1887, 45.8366, -28.6479}};
  const std::string bytes = "w2\r\n" + a465::FormatWhereReply(a465::Where::kActual, reading) + "test> ";
  for (auto _ : state) {
    a465::ReplyReader reader("test> ");
    reader.Feed(bytes);
    std::string problem;
    benchmark::DoNotOptimize(a465::ParseWhere(a465::Where::kActual, a465::ParseReply("w2\r", reader.lines()), &problem));
  }
}
BENCHMARK(BM_ParseWhereReply);

void BM_DecodeJointState(benchmark::State& state) {
  rmc_lcm::joint_state_t message{};
  message.schema_version = rmc_lcm::joint_state_t::SCHEMA_VERSION;
  message.num_joints = 6;
  message.actual_rad.assign(6, 0.5);
  message.commanded_rad.assign(6, 0.5);
  std::string bytes(static_cast<std::size_t>(message.getEncodedSize()), '\0');
  message.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  for (auto _ : state) {
    std::string error;
    benchmark::DoNotOptimize(
        DecodeMessage<rmc_lcm::joint_state_t>("RMC_JOINT_STATE", bytes.data(), static_cast<int>(bytes.size()), &error));
  }
}
BENCHMARK(BM_DecodeJointState);

struct Rig {
  Rig() {
    EmulatorOptions options;
    options.initial_joints_rad = kStart;
    options.time_scale = 1000.0;  // motions take no time worth measuring: the exchanges are measured
    const RobotModel robot = LoadRobotFile(std::string(RMC_SOURCE_DIR) + "/config/robots/crs_a465.yaml");
    emulator = std::make_unique<C500cEmulator>(std::make_shared<NominalArm>(robot), options);
    serial.device = emulator->device_path();
    SessionOptions session_options;
    // The bridge's limits: the robot file's joints, readings that may change 1000 times faster than the A465's.
    for (int i = 0; i < 6; ++i) session_options.limits.joints[i] = robot.joint_limits[static_cast<std::size_t>(i)];
    for (double& speed : session_options.limits.max_speed_rad_s) speed *= 1000.0;
    session = std::make_unique<ControllerSession>(port, serial, session_options);
    session->Connect();
  }
  std::unique_ptr<C500cEmulator> emulator;
  SerialSettings serial;
  SerialPort port;
  std::unique_ptr<ControllerSession> session;
};

// One query over the pseudo-terminal: write "w2", the emulator's thread answers, read to the prompt, parse.
void BM_SessionReadActual(benchmark::State& state) {
  Rig rig;
  for (auto _ : state) {
    const Outcome<ControllerPosition> position = rig.session->Read(a465::Where::kActual);
    if (!position.ok()) state.SkipWithError(position.message.c_str());
  }
}
BENCHMARK(BM_SessionReadActual)->Unit(benchmark::kMicrosecond);

// One step of a campaign as the bridge makes it: a 1 mm straight line (w2, w4, here, wshift, moves) and the wait
// for its end (w4, w0 until done, w2), back and forth.
void BM_SessionStraightStep(benchmark::State& state) {
  Rig rig;
  double direction = 1.0;
  for (auto _ : state) {
    RigidTransformParameters step;
    step.x = 0.001 * direction;
    direction = -direction;
    const Outcome<Done> sent = rig.session->MoveStraightBy(step, std::chrono::steady_clock::now() + std::chrono::seconds(5));
    if (!sent.ok()) state.SkipWithError(sent.message.c_str());
    const Outcome<ControllerPosition> done = rig.session->WaitUntilFinished(std::chrono::milliseconds(5000));
    if (!done.ok()) state.SkipWithError(done.message.c_str());
  }
}
BENCHMARK(BM_SessionStraightStep)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace rmc::lab
