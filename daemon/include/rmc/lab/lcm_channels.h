// The LCM channels of the lab system and the message type each carries (docs/messages.md). One place, so that
// publishers and subscribers cannot disagree on a name.
#pragma once

namespace rmc::lab::channels {

inline constexpr char kHeartbeat[] = "RMC_HEARTBEAT";                   // heartbeat_t, every process
inline constexpr char kJointState[] = "RMC_JOINT_STATE";                // joint_state_t, a465-bridge
inline constexpr char kMoveCommand[] = "RMC_MOVE_COMMAND";              // move_command_t, rmcd -> a465-bridge
inline constexpr char kMoveStatus[] = "RMC_MOVE_STATUS";                // move_status_t, a465-bridge -> rmcd
inline constexpr char kBridgeSession[] = "RMC_BRIDGE_SESSION";          // bridge_session_t, a465-bridge
inline constexpr char kCaptureRequest[] = "RMC_CAPTURE_REQUEST";        // capture_request_t, rmcd -> sensors
inline constexpr char kCameraFrame[] = "RMC_CAMERA_FRAME";              // camera_frame_t, camera
inline constexpr char kDisplacement[] = "RMC_DISPLACEMENT";             // displacement_reading_t, sensor
inline constexpr char kRulerMeasurement[] = "RMC_RULER_MEASUREMENT";    // ruler_measurement_t, rmcd
inline constexpr char kCampaignCommand[] = "RMC_CAMPAIGN_COMMAND";      // campaign_command_t, operator -> rmcd
inline constexpr char kCampaignStatus[] = "RMC_CAMPAIGN_STATUS";        // campaign_status_t, rmcd
inline constexpr char kCalibrationResult[] = "RMC_CALIBRATION_RESULT";  // calibration_result_t, rmcd

}  // namespace rmc::lab::channels
