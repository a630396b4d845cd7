// rmcd's campaign as a pure state machine: events in (campaign commands, move status, joint state, heartbeats,
// frames, displacement readings, the measurement of a frame, the solve's result, time), actions out (encoded LCM
// messages to publish, a frame to measure, a solve to run). No I/O and no clock of its own: every event carries
// `now` (us since the epoch), so that replaying a campaign's log reproduces the campaign exactly (campaign_log.h).
// States and the messages exchanged: docs/rmcd.md.
#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "rmc/core/campaign.h"
#include "rmc/core/forward_kinematics.h"
#include "rmc/rmcd/rmcd_config.h"
#include "rmc_lcm/calibration_result_t.hpp"
#include "rmc_lcm/camera_frame_t.hpp"
#include "rmc_lcm/campaign_command_t.hpp"
#include "rmc_lcm/campaign_status_t.hpp"
#include "rmc_lcm/displacement_reading_t.hpp"
#include "rmc_lcm/heartbeat_t.hpp"
#include "rmc_lcm/joint_state_t.hpp"
#include "rmc_lcm/move_status_t.hpp"
#include "rmc_lcm/ruler_measurement_t.hpp"

namespace rmc::lab {

// One message for LCM (and the campaign's log).
struct OutMessage {
  std::string channel;
  std::vector<uint8_t> bytes;
};

// A frame and its displacement reading, to be measured by the vision pipeline (rmcd_measurement.h); the answer
// comes back as OnRulerMeasurement.
struct MeasureRequest {
  int64_t request_id = 0;
  int placement = 0;
  int step = 0;
  bool first_of_placement = false;  // forget the previous frame's tracked lines
  rmc_lcm::camera_frame_t frame;
  double distance_m = 0.0;                 // the displacement reading
  std::optional<double> prior_axis_x_m;    // where the optical axis should pierce the ruler, ruler x
};

// ISO 9283 position repeatability as the camera sees it: the pierce point of the optical axis on the ruler and the
// sensor's distance, (c_x, c_y, t), of every approach to the taught pose.
struct RepeatabilityResult {
  std::vector<std::array<double, 3>> positions_m;
  std::array<double, 3> mean_m{};
  double mean_distance_m = 0.0;   // l-bar: mean distance of the positions from their mean
  double sigma_distance_m = 0.0;  // S_l, sample standard deviation of those distances
  double rp_m = 0.0;              // RP = l-bar + 3 S_l
};

// The repeatability figures of `positions` (at least two).
RepeatabilityResult ComputeRepeatability(const std::vector<std::array<double, 3>>& positions_m);

class CampaignMachine {
 public:
  using State = int8_t;  // rmc_lcm::campaign_status_t::STATE_*

  explicit CampaignMachine(RmcdConfig config);

  // Events. Each first fires what is due at `now` (timeouts), then handles the message.
  void OnCampaignCommand(const rmc_lcm::campaign_command_t& command, int64_t now);
  void OnMoveStatus(const rmc_lcm::move_status_t& status, int64_t now);
  void OnJointState(const rmc_lcm::joint_state_t& state, int64_t now);
  void OnHeartbeat(const rmc_lcm::heartbeat_t& heartbeat, int64_t now);
  void OnCameraFrame(const rmc_lcm::camera_frame_t& frame, int64_t now);
  void OnDisplacement(const rmc_lcm::displacement_reading_t& reading, int64_t now);
  // The measurement of the frame of a MeasureRequest (made and published by the daemon).
  void OnRulerMeasurement(const rmc_lcm::ruler_measurement_t& measurement, int64_t now);
  // The solve of a SOLVING campaign is done (published by the daemon): DONE, or FAILED when it did not succeed.
  void OnCalibrationResult(const rmc_lcm::calibration_result_t& result, int64_t now);
  // Time passing: timeouts, retries.
  void OnTime(int64_t now);
  // The daemon restarted and replayed the log: a move in flight is commanded again and a frame requested but not
  // measured is requested again, with new ids; a solve under way is started again.
  void OnResume(int64_t now);
  // A command the daemon refused before the machine saw it (a bad campaign name, a folder that exists).
  void Refuse(const rmc_lcm::campaign_command_t& command, const std::string& reason, int64_t now);
  // The campaign cannot go on (its log cannot be written): FAILED, with the reason.
  void Fail(const std::string& reason, int64_t now);
  // A problem outside the campaign (an undecodable message): it joins the status' errors.
  void NoteError(const std::string& error, int64_t now);

  // Actions, each taken once.
  std::vector<OutMessage> TakeMessages();
  std::optional<MeasureRequest> TakeMeasureRequest();
  bool TakeSolveRequest();

  // Would a START be accepted now (no campaign under way)?
  bool CanStart() const;
  // A campaign that is over: DONE, ABORTED, FAILED (the daemon then closes its log).
  bool Finished() const;
  bool Active() const { return !campaign_name_.empty() && !Finished(); }
  // Is this request id one the machine waits for (the daemon logs only such frames)?
  bool WantsRequest(int64_t request_id) const;

  rmc_lcm::campaign_status_t Status(int64_t now) const;
  State state() const { return state_; }
  const std::string& campaign_name() const { return campaign_name_; }
  bool repeatability() const { return repeatability_; }
  // What was measured: every placement of the configuration, every measured image (calibration campaigns).
  Campaign MeasuredCampaign() const;
  const std::optional<RepeatabilityResult>& repeatability_result() const { return repeatability_result_; }
  const RmcdConfig& config() const { return config_; }
  // Replaces the configuration (SIGHUP). Refused (false, *why) while a campaign is under way and the robot or the
  // placements differ.
  bool Reconfigure(const RmcdConfig& config, std::string* why);

 private:
  enum class Phase { kNone, kNeedMove, kMoving, kCapturing, kMeasuring };
  struct Target {
    JointVector q{};
    bool capture = true;  // false: an approach pose of a repeatability campaign
    int step = 0;
  };

  void Advance(int64_t now);
  void Start(const rmc_lcm::campaign_command_t& command, bool repeatability, int64_t now);
  void Confirm(const rmc_lcm::campaign_command_t& command, int64_t now);
  // The targets of the current placement from the taught joints; "" or why they cannot be used.
  std::string PlanTargets(const JointVector& q_taught);
  std::string CheckTarget(const JointVector& q, bool check_step) const;
  void CommandMove(int64_t now);
  void RequestCapture(int64_t now);
  void TryMeasure();
  void CaptureFailed(const std::string& why, int64_t now);
  bool TooManyFailures(const char* what, int* failures, int retries, const std::string& why, int64_t now);
  void MoveFailed(const std::string& why, int64_t now);
  void StepMeasured(int64_t now);
  void Pause(const std::string& reason, int64_t now);
  void Finish(State state, const std::string& reason);
  void Error(const std::string& error);
  void EmitStatusIfChanged(int64_t now);
  int64_t NextId(int64_t now);
  bool BridgeFresh(int64_t now, std::string* why) const;
  void Acknowledge(const rmc_lcm::campaign_command_t& command, const std::string& result);
  template <typename Message>
  void Emit(const std::string& channel, const Message& message);

  RmcdConfig config_;
  Kinematics fk_nominal_;

  State state_;
  std::string campaign_name_;
  bool repeatability_ = false;
  std::string reason_ = "no campaign";
  int placement_ = -1;
  std::vector<Target> targets_;
  size_t cursor_ = 0;
  Phase phase_ = Phase::kNone;
  bool pause_requested_ = false;
  std::string holding_;  // why a move waits (the bridge's heartbeat), "" when it does not

  int64_t next_id_ = 1;
  int64_t move_id_ = 0;
  int64_t request_id_ = 0;
  int64_t deadline_ = 0;
  int64_t move_not_before_ = 0;  // a failed move is commanded again from then on
  int move_failures_ = 0;
  int capture_failures_ = 0;
  std::optional<rmc_lcm::camera_frame_t> frame_;
  std::optional<rmc_lcm::displacement_reading_t> reading_;
  std::optional<MeasureRequest> measure_request_;
  bool solve_request_ = false;

  std::optional<rmc_lcm::joint_state_t> joint_state_;
  int64_t joint_state_utime_ = 0;
  std::optional<JointVector> position_;  // where the joints are, by the last joint state or FINISHED
  int64_t bridge_heartbeat_utime_ = 0;
  int8_t bridge_health_ = 0;
  std::string bridge_detail_;

  std::vector<RulerObservation> observations_;
  std::vector<double> reference_axis_x_m_;  // per placement: c_x of its reference image
  std::vector<std::array<double, 3>> repeat_positions_m_;
  std::optional<RepeatabilityResult> repeatability_result_;
  int measurements_total_ = 0;

  int64_t last_command_id_ = 0;
  std::string last_command_result_;
  std::deque<std::string> errors_;

  std::vector<OutMessage> outbox_;
  std::optional<rmc_lcm::campaign_status_t> last_status_;
};

}  // namespace rmc::lab
