#include "rmc/rmcd/campaign_log.h"

#include <lcm/eventlog.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <string>

#include "rmc/lab/lcm_channels.h"
#include "rmc/lab/lcm_decode.h"

namespace rmc::lab {
namespace {

// LCM's log format: per event, the sync word, event number, timestamp, channel length, data length (big-endian),
// the channel's bytes and the data.
constexpr uint32_t kSyncWord = 0xEDA1DA01u;
constexpr int kHeaderBytes = 4 + 8 + 8 + 4 + 4;
constexpr int32_t kMaxChannelBytes = 1000;       // LCM's own limit
constexpr int32_t kMaxDataBytes = 256 << 20;     // far above any rmc message (a 1280 x 1024 x 16-bit frame)

uint64_t BigEndian(const unsigned char* bytes, int count) {
  uint64_t value = 0;
  for (int i = 0; i < count; ++i) value = (value << 8) | bytes[i];
  return value;
}

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

// Decodes a message for `handler`; an undecodable one becomes an error of the status. Always true: the channel is
// one rmcd listens to.
template <typename Message>
bool Feed(CampaignMachine& machine, void (CampaignMachine::*handler)(const Message&, int64_t),
          const std::string& channel, const void* data, int size, int64_t now) {
  std::string error;
  const std::optional<Message> message = DecodeMessage<Message>(channel, data, size, &error);
  if (message) {
    (machine.*handler)(*message, now);
  } else {
    machine.NoteError(error, now);
  }
  return true;
}

}  // namespace

LogReadResult ReadCampaignLog(const std::string& path, const std::function<void(const LogEvent&)>& handle) {
  std::unique_ptr<std::FILE, FileCloser> file(std::fopen(path.c_str(), "rb"));
  if (!file) throw CampaignLogError(path + ": cannot be opened: " + std::strerror(errno));
  std::error_code ec;
  const auto size = static_cast<int64_t>(std::filesystem::file_size(path, ec));
  LogReadResult result;
  LogEvent event;
  while (result.good_bytes < size) {
    unsigned char header[kHeaderBytes];
    const int64_t remaining = size - result.good_bytes;
    const auto drop = [&](const std::string& what) {
      result.warning = path + ": " + what + " at byte " + std::to_string(result.good_bytes) + " (" +
                       std::to_string(remaining) + " bytes) was dropped";
    };
    const size_t got = std::fread(header, 1, kHeaderBytes, file.get());
    if (result.events == 0 && (got < 4 || BigEndian(header, 4) != kSyncWord)) {
      throw CampaignLogError(path + ": not an LCM log (no sync word at its start)");
    }
    if (got != static_cast<size_t>(kHeaderBytes)) {
      drop("a truncated last event");
      break;
    }
    if (BigEndian(header, 4) != kSyncWord) {
      drop("a corrupt last event (no sync word)");
      break;
    }
    event.utime = static_cast<int64_t>(BigEndian(header + 12, 8));
    const auto channel_bytes = static_cast<int32_t>(BigEndian(header + 20, 4));
    const auto data_bytes = static_cast<int32_t>(BigEndian(header + 24, 4));
    if (channel_bytes <= 0 || channel_bytes > kMaxChannelBytes || data_bytes < 0 || data_bytes > kMaxDataBytes) {
      drop("a corrupt last event (channel length " + std::to_string(channel_bytes) + ", data length " +
           std::to_string(data_bytes) + ")");
      break;
    }
    event.channel.resize(static_cast<size_t>(channel_bytes));
    event.data.resize(static_cast<size_t>(data_bytes));
    if (std::fread(event.channel.data(), 1, event.channel.size(), file.get()) != event.channel.size() ||
        std::fread(event.data.data(), 1, event.data.size(), file.get()) != event.data.size()) {
      drop("a truncated last event");
      break;
    }
    result.good_bytes += kHeaderBytes + channel_bytes + data_bytes;
    ++result.events;
    handle(event);
  }
  return result;
}

CampaignLogWriter::CampaignLogWriter(const std::string& path, int64_t keep_bytes, int64_t events) : path_(path) {
  std::error_code ec;
  if (std::filesystem::exists(path, ec)) {
    std::filesystem::resize_file(path, static_cast<std::uintmax_t>(keep_bytes), ec);
    if (ec) throw CampaignLogError(path + ": cannot cut off its broken tail: " + ec.message());
  }
  log_ = lcm_eventlog_create(path.c_str(), "a");
  if (log_ == nullptr) throw CampaignLogError(path + ": cannot be opened for writing: " + std::strerror(errno));
  log_->eventcount = events;
}

CampaignLogWriter::~CampaignLogWriter() {
  if (log_ != nullptr) lcm_eventlog_destroy(log_);
}

void CampaignLogWriter::Write(const std::string& channel, const void* data, int size, int64_t utime) {
  lcm_eventlog_event_t event;
  event.eventnum = log_->eventcount;
  event.timestamp = utime;
  event.channellen = static_cast<int32_t>(channel.size());
  event.datalen = size;
  event.channel = const_cast<char*>(channel.c_str());
  event.data = const_cast<void*>(data);
  // Flushed per event: after a kill the log holds everything up to at most a part of the last event.
  if (lcm_eventlog_write_event(log_, &event) != 0 || std::fflush(log_->f) != 0) {
    throw CampaignLogError(path_ + ": cannot write: " + std::strerror(errno));
  }
}

bool FeedInbound(CampaignMachine& machine, const std::string& channel, const void* data, int size, int64_t now) {
  using M = CampaignMachine;
  if (channel == channels::kCampaignCommand) return Feed(machine, &M::OnCampaignCommand, channel, data, size, now);
  if (channel == channels::kMoveStatus) return Feed(machine, &M::OnMoveStatus, channel, data, size, now);
  if (channel == channels::kJointState) return Feed(machine, &M::OnJointState, channel, data, size, now);
  if (channel == channels::kHeartbeat) return Feed(machine, &M::OnHeartbeat, channel, data, size, now);
  if (channel == channels::kCameraFrame) return Feed(machine, &M::OnCameraFrame, channel, data, size, now);
  if (channel == channels::kDisplacement) return Feed(machine, &M::OnDisplacement, channel, data, size, now);
  return false;
}

ReplayResult ReplayCampaignLog(const std::string& path, const RmcdConfig& config,
                               const std::function<void(const OutMessage&)>& on_message) {
  ReplayResult replay;
  replay.machine = std::make_unique<CampaignMachine>(config);
  CampaignMachine& machine = *replay.machine;
  replay.read = ReadCampaignLog(path, [&](const LogEvent& e) {
    const int size = static_cast<int>(e.data.size());
    replay.last_utime = e.utime;
    std::string error;
    if (FeedInbound(machine, e.channel, e.data.data(), size, e.utime)) {
      // handled
    } else if (e.channel == channels::kRulerMeasurement) {
      if (auto m = DecodeMessage<rmc_lcm::ruler_measurement_t>(e.channel, e.data.data(), size, &error)) {
        machine.OnRulerMeasurement(*m, e.utime);
      }
    } else if (e.channel == channels::kCalibrationResult) {
      if (auto m = DecodeMessage<rmc_lcm::calibration_result_t>(e.channel, e.data.data(), size, &error)) {
        machine.OnCalibrationResult(*m, e.utime);
      }
    } else if (e.channel == kResumeChannel) {
      machine.OnResume(e.utime);
    } else {
      machine.OnTime(e.utime);  // one of rmcd's own messages: the time it was sent at
    }
    for (const OutMessage& m : machine.TakeMessages()) {
      if (on_message) on_message(m);
    }
    machine.TakeMeasureRequest();
    machine.TakeSolveRequest();
  });
  return replay;
}

Campaign CampaignFromLog(const std::string& log_path, const RmcdConfig& config) {
  const ReplayResult replay = ReplayCampaignLog(log_path, config);
  Campaign campaign = replay.machine->MeasuredCampaign();
  // Only the placements that were measured, in their order.
  std::map<int, int> renumbered;
  for (const RulerObservation& o : campaign.ruler) renumbered.emplace(o.placement, 0);
  std::vector<RulerPlacement> placements;
  for (auto& [old_index, new_index] : renumbered) {
    new_index = static_cast<int>(placements.size());
    placements.push_back(campaign.placements[static_cast<size_t>(old_index)]);
  }
  for (RulerObservation& o : campaign.ruler) o.placement = renumbered[o.placement];
  campaign.placements = std::move(placements);
  return campaign;
}

}  // namespace rmc::lab
