// Shared helpers of the lab test programs (test_lab_serial.cc, test_lab_bridge.cc): a temporary folder for the
// emulator's terminal link, the start posture, and joint comparisons to the wire's resolution.
#pragma once

#include <gtest/gtest.h>

#include <stdlib.h>
#include <unistd.h>

#include <chrono>
#include <stdexcept>
#include <string>
#include <vector>

#include "rmc/core/inverse_kinematics.h"
#include "rmc/core/robot_model.h"
#include "rmc/lab/motion_limits.h"

namespace rmc::lab::testing {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRadPerDeg = kPi / 180.0;
// The wire carries four decimals of a degree: joint angles come back to within half of that.
constexpr double kWireJointTolerance = 0.00005 * kRadPerDeg * 1.01;
// And four decimals of a millimetre.
constexpr double kWireLengthTolerance = 0.00005e-3 * 1.01;

// A posture of the A465 away from singularities and limits, in rad.
inline const JointVector kStart{0.2, -0.4, 0.9, 0.3, 0.8, -0.5};

// The bridge's limits for `model` with an emulator running `time_scale` times faster than the A465 (whose top speeds
// the emulator's options hold by default): its joint readings may change that much faster.
inline MotionLimits LimitsFor(const RobotModel& model, double time_scale) {
  MotionLimits limits;
  for (int i = 0; i < 6; ++i) limits.joints[i] = model.joint_limits[static_cast<std::size_t>(i)];
  for (double& speed : limits.max_speed_rad_s) speed *= time_scale;
  return limits;
}

// AddressSanitizer keeps freed memory in quarantine (256 MB by default): resident memory says nothing of a bound
// there. The Release pass checks it.
#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kResidentMemoryMeaningful = false;
#else
inline constexpr bool kResidentMemoryMeaningful = true;
#endif

// A move's deadline `seconds` from now.
inline std::chrono::steady_clock::time_point SecondsFromNow(double seconds) {
  return std::chrono::steady_clock::now() +
         std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(seconds));
}

// A folder under /tmp, removed with the files named in `files` when the object goes.
class TempDirectory {
 public:
  explicit TempDirectory(std::vector<std::string> files) : files_(std::move(files)) {
    char pattern[] = "/tmp/rmc_lab_test_XXXXXX";
    const char* made = ::mkdtemp(pattern);
    if (made == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = made;
  }
  ~TempDirectory() {
    for (const std::string& name : files_) ::unlink(File(name).c_str());
    ::rmdir(path_.c_str());
  }
  std::string File(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::vector<std::string> files_;
  std::string path_;
};

template <typename Joints>
void ExpectJointsNear(const Joints& actual, const JointVector& expected, double tolerance) {
  ASSERT_EQ(actual.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_NEAR(actual[i], expected[i], tolerance) << "joint " << i + 1;
  }
}

}  // namespace rmc::lab::testing
