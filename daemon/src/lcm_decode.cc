// Names of the rmc message types by fingerprint, and the messages of failed decodes (lcm_decode.h).
#include "rmc/lab/lcm_decode.h"

#include <cstdio>
#include <utility>

#include "rmc_lcm/bridge_session_t.hpp"
#include "rmc_lcm/calibration_result_t.hpp"
#include "rmc_lcm/camera_frame_t.hpp"
#include "rmc_lcm/campaign_command_t.hpp"
#include "rmc_lcm/campaign_status_t.hpp"
#include "rmc_lcm/capture_request_t.hpp"
#include "rmc_lcm/displacement_reading_t.hpp"
#include "rmc_lcm/heartbeat_t.hpp"
#include "rmc_lcm/joint_state_t.hpp"
#include "rmc_lcm/move_command_t.hpp"
#include "rmc_lcm/move_status_t.hpp"
#include "rmc_lcm/ruler_measurement_t.hpp"

namespace rmc::lab {

namespace {

template <typename Message>
std::pair<int64_t, const char*> Entry() {
  return {Message::getHash(), Message::getTypeName()};
}

}  // namespace

std::string RmcTypeOfFingerprint(int64_t fingerprint) {
  static const std::pair<int64_t, const char*> kTypes[] = {
      Entry<rmc_lcm::heartbeat_t>(),          Entry<rmc_lcm::joint_state_t>(),
      Entry<rmc_lcm::move_command_t>(),       Entry<rmc_lcm::move_status_t>(),     Entry<rmc_lcm::bridge_session_t>(),
      Entry<rmc_lcm::capture_request_t>(),    Entry<rmc_lcm::camera_frame_t>(),
      Entry<rmc_lcm::displacement_reading_t>(), Entry<rmc_lcm::ruler_measurement_t>(),
      Entry<rmc_lcm::campaign_command_t>(),   Entry<rmc_lcm::campaign_status_t>(),
      Entry<rmc_lcm::calibration_result_t>()};
  for (const auto& [hash, name] : kTypes) {
    if (hash == fingerprint) return std::string("rmc_lcm.") + name;
  }
  return "";
}

namespace internal {

std::string DescribeDecodeFailure(const std::string& channel, const std::string& expected_type, const void* data,
                                  int size, int decoded, int64_t expected_fingerprint) {
  const std::string where = "channel " + channel + ": ";
  if (data == nullptr || size < 8) {
    return where + std::to_string(size < 0 ? 0 : size) + " bytes, too short for any LCM message (expected type " +
           expected_type + ")";
  }
  // Every LCM message starts with its type's 64-bit fingerprint, big-endian.
  const auto* bytes = static_cast<const unsigned char*>(data);
  uint64_t fingerprint = 0;
  for (int i = 0; i < 8; ++i) fingerprint = (fingerprint << 8) | bytes[i];
  if (static_cast<int64_t>(fingerprint) != expected_fingerprint) {
    const std::string actual = RmcTypeOfFingerprint(static_cast<int64_t>(fingerprint));
    if (!actual.empty()) return where + "expected type " + expected_type + ", got " + actual;
    char hex[32];
    std::snprintf(hex, sizeof(hex), "0x%016llx", static_cast<unsigned long long>(fingerprint));
    return where + "expected type " + expected_type + ", got a message of an unknown type (fingerprint " + hex + ")";
  }
  if (decoded < 0) {
    return where + expected_type + " message is truncated or malformed (" + std::to_string(size) + " bytes)";
  }
  return where + expected_type + " message followed by " + std::to_string(size - decoded) + " unexpected bytes";
}

}  // namespace internal

}  // namespace rmc::lab
