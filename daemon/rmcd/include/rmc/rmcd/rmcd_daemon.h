// rmcd's loop: LCM in and out, the campaign machine, the campaign's log and directory, the measurement of frames,
// the solve in a thread of its own, heartbeat and status once a second, resuming after a restart. One thread
// handles LCM; handlers decode, log and hand messages to the machine, then carry out its actions at once.
#pragma once

#include <csignal>
#include <cstdint>
#include <future>
#include <memory>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "rmc/lab/lcm_subscription.h"
#include "rmc/rmcd/campaign_log.h"
#include "rmc/rmcd/campaign_machine.h"
#include "rmc/rmcd/frame_measurement.h"
#include "rmc/rmcd/rmcd_config.h"

namespace rmc::lab {

// Marks the campaign under way in the output directory: its name, so that a restarted rmcd knows what to resume.
inline constexpr char kActiveCampaignFileName[] = "active-campaign";

int64_t NowUtime();

class RmcDaemon {
 public:
  // Subscribes to rmcd's channels. Throws std::invalid_argument when the vision pipeline refuses the camera or
  // ruler, std::runtime_error when the output directory cannot be made.
  RmcDaemon(lcm::LCM& lcm, RmcdConfig config);
  ~RmcDaemon();
  RmcDaemon(const RmcDaemon&) = delete;
  RmcDaemon& operator=(const RmcDaemon&) = delete;

  // Resumes the campaign the output directory names as under way, from its log. Returns what it did, for the
  // journal ("" when there was nothing to resume); a warning about a dropped tail of the log is part of it. Throws
  // CampaignLogError for a log that cannot be replayed.
  std::string Resume();

  // Handles LCM messages for up to `timeout_ms`, then what is due (heartbeat, status, timeouts, a solve's end).
  void Poll(int timeout_ms);
  // Polls until `stop` is non-zero; `reload` non-zero asks for `reload_config` (then reset to 0 by the caller).
  void Run(const volatile std::sig_atomic_t& stop);

  // Replaces the configuration; "" when done, otherwise why it was refused (the old one stays).
  std::string Reload(const RmcdConfig& config);
  // Closes the log (SIGTERM).
  void Shutdown();

  const CampaignMachine& machine() const { return *machine_; }
  // One line for sd_notify STATUS= and the journal.
  std::string StatusLine() const;

 private:
  void OnMessage(const void* data, int size, const std::string& channel);
  void StartCampaign(const rmc_lcm::campaign_command_t& command, const void* data, int size, int64_t now);
  void Log(const std::string& channel, const void* data, int size, int64_t now);
  void Publish(const OutMessage& unsigned_message, int64_t now);
  // A move command with this process's sender session and the bridge's session, signed (move_auth.h).
  OutMessage SignedMove(const OutMessage& message) const;
  void OnBridgeSession(const void* data, int size, const std::string& channel);
  void Drain(int64_t now);
  void Tick(int64_t now);
  void CloseCampaign();
  std::string CampaignDirectory() const;

  lcm::LCM& lcm_;
  RmcdConfig config_;
  std::unique_ptr<CampaignMachine> machine_;
  std::unique_ptr<FrameMeasurement> measurement_;
  std::unique_ptr<CampaignLogWriter> log_;
  bool campaign_open_ = false;  // a campaign of this process is under way (its log may have failed)
  std::vector<std::unique_ptr<LcmSubscription>> subscriptions_;
  std::future<rmc_lcm::calibration_result_t> solve_;
  const int64_t start_utime_;
  const int64_t sender_session_;  // drawn at start: the bridge retires the previous process's commands
  int64_t bridge_session_ = 0;    // the bridge's, from its last signed bridge_session_t; 0 before
  int64_t bridge_process_start_utime_ = 0;  // of that bridge process: an older one's announcement is a replay
  // The newest joint state and bridge heartbeat received, with their times: a new campaign's log starts with them,
  // so that its replay knows what the live machine knew when the campaign started.
  LogEvent last_joint_state_;
  LogEvent last_bridge_heartbeat_;
  int64_t heartbeat_sequence_ = 0;
  int64_t next_heartbeat_ = 0;
  int64_t next_status_ = 0;
};

}  // namespace rmc::lab
