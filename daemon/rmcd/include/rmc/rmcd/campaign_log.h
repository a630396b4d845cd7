// The campaign's record: every LCM message rmcd receives or sends during a campaign, in the order the campaign
// machine saw them, in an LCM log (lcm-logplayer reads it) at <campaign dir>/campaign.lcmlog, flushed per event.
// Replaying it through a CampaignMachine gives back the campaign exactly, which is how rmcd resumes after SIGKILL
// and how `rmc-solve --lcm-log` redoes the daemon's solve offline (docs/rmcd.md, "The log").
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "rmc/core/campaign.h"
#include "rmc/rmcd/campaign_machine.h"
#include "rmc/rmcd/rmcd_config.h"

typedef struct _lcm_eventlog_t lcm_eventlog_t;

namespace rmc::lab {

// A log-only channel: rmcd restarted and resumed the campaign here (a heartbeat_t of rmcd, detail saying so).
inline constexpr char kResumeChannel[] = "RMCD_RESUMED";

// Any problem with a campaign log that makes it unusable; what() names the file.
class CampaignLogError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct LogEvent {
  int64_t utime = 0;  // the machine's clock when it handled the message
  std::string channel;
  std::vector<uint8_t> data;
};

struct LogReadResult {
  int64_t events = 0;
  int64_t good_bytes = 0;  // the length of the whole events read; a broken tail lies beyond
  std::string warning;     // "" or what was dropped ("a truncated last event (37 bytes) was dropped")
};

// Reads every whole event of the log at `path` in order, handing each to `handle`. A truncated or corrupt tail (a
// kill during a write) is dropped with a warning. Throws CampaignLogError when the file cannot be read or does
// not start as an LCM log.
LogReadResult ReadCampaignLog(const std::string& path, const std::function<void(const LogEvent&)>& handle);

// Appends events to a log, each flushed to the file at once.
class CampaignLogWriter {
 public:
  // Opens (creating) `path` for appending after its first `keep_bytes` bytes (the rest, a broken tail, is cut
  // off); `events` is how many events those hold. Throws CampaignLogError.
  CampaignLogWriter(const std::string& path, int64_t keep_bytes, int64_t events);
  ~CampaignLogWriter();
  CampaignLogWriter(const CampaignLogWriter&) = delete;
  CampaignLogWriter& operator=(const CampaignLogWriter&) = delete;

  // Throws CampaignLogError when the event cannot be written.
  void Write(const std::string& channel, const void* data, int size, int64_t utime);
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  lcm_eventlog_t* log_ = nullptr;
};

// Hands a message that rmcd received on `channel` to the machine (decoded; an undecodable one becomes an error of
// the status). False when rmcd does not listen to that channel.
bool FeedInbound(CampaignMachine& machine, const std::string& channel, const void* data, int size, int64_t now);

struct ReplayResult {
  std::unique_ptr<CampaignMachine> machine;
  LogReadResult read;
  int64_t last_utime = 0;
};

// A machine with `config` that has seen every event of the log: inbound messages are handed to it, rmcd's own
// measurements, results and resumptions too, its other outbound messages stand for the time they were sent at.
// The machine's actions are dropped; the messages it emits go to `on_message` when given (to compare a replay with
// the run it replays). Throws CampaignLogError.
ReplayResult ReplayCampaignLog(const std::string& path, const RmcdConfig& config,
                               const std::function<void(const OutMessage&)>& on_message = {});

// The campaign a log recorded, as the daemon solves it: the measured placements (renumbered from 0 when some were
// never measured), every measured image with the commanded joint angles, the configuration's noise as weights.
// Throws CampaignLogError.
Campaign CampaignFromLog(const std::string& log_path, const RmcdConfig& config);

}  // namespace rmc::lab
