#include "rmc/rmcd/rmcd_daemon.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <utility>

#include "rmc/lab/lcm_channels.h"
#include "rmc/lab/lcm_decode.h"
#include "rmc/lab/move_auth.h"
#include "rmc/rmcd/campaign_solve.h"
#include "rmc_lcm/bridge_session_t.hpp"
#include "rmc_lcm/heartbeat_t.hpp"
#include "rmc_lcm/move_command_t.hpp"
#include "text_files.h"

namespace rmc::lab {
namespace {

constexpr char kSource[] = "rmcd";
constexpr int64_t kPeriodUs = 1000000;  // heartbeat and status, once a second

// A campaign name is a folder name: letters, digits, '.', '_', '-', not starting with '.'.
std::string CampaignNameProblem(const std::string& name) {
  if (name.empty()) return "a start needs the campaign's name as its argument";
  if (name.size() > 100) return "the campaign name is longer than 100 characters";
  if (name[0] == '.') return "the campaign name '" + name + "' starts with '.'";
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
                    c == '_' || c == '-';
    if (!ok) return "the campaign name '" + name + "' has a character other than letters, digits, '.', '_', '-'";
  }
  return "";
}

template <typename Message>
std::vector<uint8_t> Encode(const Message& message) {
  std::vector<uint8_t> bytes(static_cast<size_t>(message.getEncodedSize()));
  message.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  return bytes;
}

void Remember(LogEvent* event, const std::string& channel, const void* data, int size, int64_t now) {
  event->utime = now;
  event->channel = channel;
  const auto* bytes = static_cast<const uint8_t*>(data);
  event->data.assign(bytes, bytes + size);
}

}  // namespace

int64_t NowUtime() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

RmcDaemon::RmcDaemon(lcm::LCM& lcm, RmcdConfig config)
    : lcm_(lcm),
      config_(std::move(config)),
      machine_(std::make_unique<CampaignMachine>(config_)),
      measurement_(std::make_unique<FrameMeasurement>(config_)),
      start_utime_(NowUtime()),
      sender_session_(RandomSessionId()) {
  std::error_code ec;
  std::filesystem::create_directories(config_.output_dir, ec);
  if (ec) throw std::runtime_error("output_dir " + config_.output_dir + ": cannot be made: " + ec.message());
  if (!config_.bridge_key) {
    std::fprintf(stderr, "rmcd: warning: %s gives no bridge_key_file: a465-bridge will refuse every move\n",
                 config_.source.c_str());
  }
  for (const char* channel : {channels::kCampaignCommand, channels::kMoveStatus, channels::kJointState,
                              channels::kHeartbeat, channels::kCameraFrame, channels::kDisplacement,
                              channels::kBridgeSession}) {
    subscriptions_.push_back(std::make_unique<LcmSubscription>(
        lcm_, channel, [this](const void* data, int size, const std::string& name) { OnMessage(data, size, name); }));
  }
}

RmcDaemon::~RmcDaemon() {
  if (solve_.valid()) solve_.wait();
}

std::string RmcDaemon::CampaignDirectory() const {
  return (std::filesystem::path(config_.output_dir) / machine_->campaign_name()).string();
}

std::string RmcDaemon::Resume() {
  const std::string marker = (std::filesystem::path(config_.output_dir) / kActiveCampaignFileName).string();
  std::error_code ec;
  if (!std::filesystem::exists(marker, ec)) return "";
  std::string name = text_files::ReadWholeFile(marker, "active-campaign file", 1024);
  while (!name.empty() && (name.back() == '\n' || name.back() == ' ')) name.pop_back();
  if (!CampaignNameProblem(name).empty()) {
    std::filesystem::remove(marker, ec);
    return marker + ": names no campaign ('" + name + "'); removed";
  }
  const std::string log_path = (std::filesystem::path(config_.output_dir) / name / kLogFileName).string();
  if (!std::filesystem::exists(log_path, ec)) {
    std::filesystem::remove(marker, ec);
    return "campaign '" + name + "' has no log " + log_path + "; nothing to resume";
  }
  ReplayResult replay = ReplayCampaignLog(log_path, config_);
  machine_ = std::move(replay.machine);
  std::string said = "resumed campaign '" + name + "' from " + std::to_string(replay.read.events) + " events of " +
                     log_path;
  if (!replay.read.warning.empty()) said += "; " + replay.read.warning;
  if (machine_->Finished()) {
    std::filesystem::remove(marker, ec);
    return said + "; it was over already";
  }
  log_ = std::make_unique<CampaignLogWriter>(log_path, replay.read.good_bytes, replay.read.events);
  campaign_open_ = true;
  const int64_t now = std::max(NowUtime(), replay.last_utime);
  rmc_lcm::heartbeat_t resumed;
  resumed.schema_version = rmc_lcm::heartbeat_t::SCHEMA_VERSION;
  resumed.utime = now;
  resumed.source = kSource;
  resumed.sequence = 0;
  resumed.process_start_utime = start_utime_;
  resumed.health = rmc_lcm::heartbeat_t::HEALTH_OK;
  resumed.detail = said;
  const std::vector<uint8_t> bytes = Encode(resumed);
  Log(kResumeChannel, bytes.data(), static_cast<int>(bytes.size()), now);
  machine_->OnResume(now);
  Drain(now);
  return said;
}

void RmcDaemon::Log(const std::string& channel, const void* data, int size, int64_t now) {
  if (!log_) return;
  try {
    log_->Write(channel, data, size, now);
  } catch (const CampaignLogError& e) {
    // A campaign that cannot be recorded cannot be resumed or solved offline: it stops here (FAILED), and the
    // log, complete up to this event, is closed.
    std::fprintf(stderr, "rmcd: %s\n", e.what());
    log_.reset();
    machine_->Fail(std::string("the campaign's log cannot be written: ") + e.what(), now);
  }
}

OutMessage RmcDaemon::SignedMove(const OutMessage& message) const {
  rmc_lcm::move_command_t command;
  if (command.decode(message.bytes.data(), 0, static_cast<int>(message.bytes.size())) < 0) return message;
  command.bridge_session = bridge_session_;
  command.sender_session = sender_session_;
  if (config_.bridge_key) SignMoveCommand(command, *config_.bridge_key);
  return OutMessage{message.channel, Encode(command)};
}

void RmcDaemon::Publish(const OutMessage& unsigned_message, int64_t now) {
  // The machine knows nothing of keys and sessions: every move is signed here, for the bridge session last heard.
  const OutMessage message =
      unsigned_message.channel == channels::kMoveCommand ? SignedMove(unsigned_message) : unsigned_message;
  Log(message.channel, message.bytes.data(), static_cast<int>(message.bytes.size()), now);
  lcm_.publish(message.channel, message.bytes.data(), static_cast<unsigned int>(message.bytes.size()));
}

void RmcDaemon::OnBridgeSession(const void* data, int size, const std::string& channel) {
  std::string error;
  const auto session = DecodeMessage<rmc_lcm::bridge_session_t>(channel, data, size, &error);
  // Only the bridge's own word counts: signed with the shared key, from the configured source.
  if (!session || session->source != config_.bridge_source || !config_.bridge_key ||
      !VerifyBridgeSession(*session, *config_.bridge_key)) {
    return;
  }
  // A recorded announcement of an earlier bridge, replayed, must not take rmcd to a dead session: only a recent one,
  // from this bridge process or a later one.
  constexpr double kMaxSessionAgeS = 10.0;
  const double age_s = (static_cast<double>(NowUtime()) - static_cast<double>(session->utime)) * 1e-6;
  if (!(std::abs(age_s) <= kMaxSessionAgeS) || session->process_start_utime < bridge_process_start_utime_) return;
  bridge_process_start_utime_ = session->process_start_utime;
  if (session->session_id != bridge_session_) {
    std::fprintf(stderr, "rmcd: %s session %lld\n", config_.bridge_source.c_str(),
                 static_cast<long long>(session->session_id));
    bridge_session_ = session->session_id;
  }
}

void RmcDaemon::OnMessage(const void* data, int size, const std::string& channel) {
  const int64_t now = NowUtime();
  std::string error;
  if (channel == channels::kBridgeSession) {
    OnBridgeSession(data, size, channel);
    return;
  }
  if (channel == channels::kCampaignCommand) {
    const auto command = DecodeMessage<rmc_lcm::campaign_command_t>(channel, data, size, &error);
    const bool start = command && (command->command == rmc_lcm::campaign_command_t::COMMAND_START ||
                                   command->command == rmc_lcm::campaign_command_t::COMMAND_START_REPEATABILITY);
    if (start && machine_->CanStart()) {
      StartCampaign(*command, data, size, now);
      Drain(now);
      return;
    }
  } else if (channel == channels::kHeartbeat) {
    // Our own heartbeats come back on a multicast provider: time passing, not news.
    const auto heartbeat = DecodeMessage<rmc_lcm::heartbeat_t>(channel, data, size, &error);
    if (heartbeat && heartbeat->source == kSource) {
      machine_->OnTime(now);
      Drain(now);
      return;
    }
    if (heartbeat && heartbeat->source == config_.bridge_source) {
      Remember(&last_bridge_heartbeat_, channel, data, size, now);
    }
  } else if (channel == channels::kJointState) {
    Remember(&last_joint_state_, channel, data, size, now);
  } else if (channel == channels::kCameraFrame) {
    // Only the frames rmcd asked for go into the log (a free-running camera would fill it).
    const auto frame = DecodeMessage<rmc_lcm::camera_frame_t>(channel, data, size, &error);
    if (frame && !machine_->WantsRequest(frame->request_id)) {
      machine_->OnTime(now);
      Drain(now);
      return;
    }
  }
  Log(channel, data, size, now);
  FeedInbound(*machine_, channel, data, size, now);
  Drain(now);
}

void RmcDaemon::StartCampaign(const rmc_lcm::campaign_command_t& command, const void* data, int size,
                              int64_t now) {
  std::string problem = CampaignNameProblem(command.argument);
  const std::filesystem::path directory = std::filesystem::path(config_.output_dir) / command.argument;
  std::error_code ec;
  if (problem.empty() && std::filesystem::exists(directory / kLogFileName, ec)) {
    problem = "campaign '" + command.argument + "' exists already (" + (directory / kLogFileName).string() +
              "); choose another name";
  }
  if (problem.empty()) {
    try {
      std::filesystem::create_directories(directory);
      log_ = std::make_unique<CampaignLogWriter>((directory / kLogFileName).string(), 0, 0);
      campaign_open_ = true;
      text_files::SaveTextAtomically("active-campaign file", command.argument + "\n",
                                     (std::filesystem::path(config_.output_dir) / kActiveCampaignFileName).string());
    } catch (const std::exception& e) {
      log_.reset();
      campaign_open_ = false;
      problem = std::string("cannot start: ") + e.what();
    }
  }
  if (!problem.empty()) {
    machine_->Refuse(command, "refused: " + problem, now);
    return;
  }
  // What the machine knows already goes first, at the times it learnt it.
  for (const LogEvent* context : {&last_bridge_heartbeat_, &last_joint_state_}) {
    if (!context->channel.empty()) {
      Log(context->channel, context->data.data(), static_cast<int>(context->data.size()), context->utime);
    }
  }
  Log(channels::kCampaignCommand, data, size, now);
  machine_->OnCampaignCommand(command, now);
}

void RmcDaemon::Drain(int64_t now) {
  for (;;) {
    for (const OutMessage& message : machine_->TakeMessages()) Publish(message, now);
    std::optional<MeasureRequest> request = machine_->TakeMeasureRequest();
    if (!request) break;
    const rmc_lcm::ruler_measurement_t measured = measurement_->Measure(*request, now);
    const std::vector<uint8_t> bytes = Encode(measured);
    Publish({channels::kRulerMeasurement, bytes}, now);
    machine_->OnRulerMeasurement(measured, now);
  }
  if (machine_->TakeSolveRequest() && !solve_.valid()) {
    const Campaign campaign = machine_->MeasuredCampaign();
    solve_ = std::async(std::launch::async, SolveAndWrite, machine_->campaign_name(), config_, campaign,
                        CampaignDirectory());
  }
  if (machine_->Finished() && campaign_open_) CloseCampaign();
}

void RmcDaemon::CloseCampaign() {
  if (machine_->repeatability() && machine_->repeatability_result() &&
      machine_->state() == rmc_lcm::campaign_status_t::STATE_DONE) {
    try {
      WriteRepeatabilityFile(machine_->campaign_name(), *machine_->repeatability_result(),
                             (std::filesystem::path(CampaignDirectory()) / kRepeatabilityFileName).string());
    } catch (const std::exception& e) {
      std::fprintf(stderr, "rmcd: %s\n", e.what());
    }
  }
  log_.reset();
  campaign_open_ = false;
  std::error_code ec;
  std::filesystem::remove(std::filesystem::path(config_.output_dir) / kActiveCampaignFileName, ec);
}

void RmcDaemon::Tick(int64_t now) {
  if (solve_.valid() && solve_.wait_for(std::chrono::seconds(0)) == std::future_status::ready) {
    const rmc_lcm::calibration_result_t result = solve_.get();
    const std::vector<uint8_t> bytes = Encode(result);
    Publish({channels::kCalibrationResult, bytes}, now);
    machine_->OnCalibrationResult(result, now);
  }
  machine_->OnTime(now);
  if (now >= next_heartbeat_) {
    next_heartbeat_ = now + kPeriodUs;
    rmc_lcm::heartbeat_t heartbeat;
    heartbeat.schema_version = rmc_lcm::heartbeat_t::SCHEMA_VERSION;
    heartbeat.utime = now;
    heartbeat.source = kSource;
    heartbeat.sequence = heartbeat_sequence_++;
    heartbeat.process_start_utime = start_utime_;
    const bool paused = machine_->state() == rmc_lcm::campaign_status_t::STATE_PAUSED ||
                        machine_->state() == rmc_lcm::campaign_status_t::STATE_FAILED;
    heartbeat.health = paused ? rmc_lcm::heartbeat_t::HEALTH_DEGRADED : rmc_lcm::heartbeat_t::HEALTH_OK;
    heartbeat.detail = paused ? machine_->Status(now).reason : "";
    Publish({channels::kHeartbeat, Encode(heartbeat)}, now);
  }
  if (now >= next_status_) {
    next_status_ = now + kPeriodUs;
    Publish({channels::kCampaignStatus, Encode(machine_->Status(now))}, now);
  }
  Drain(now);
}

void RmcDaemon::Poll(int timeout_ms) {
  lcm_.handleTimeout(timeout_ms);
  Tick(NowUtime());
}

void RmcDaemon::Run(const volatile std::sig_atomic_t& stop) {
  while (stop == 0) Poll(50);
}

std::string RmcDaemon::Reload(const RmcdConfig& config) {
  std::unique_ptr<FrameMeasurement> measurement;
  try {
    measurement = std::make_unique<FrameMeasurement>(config);
  } catch (const std::exception& e) {
    return std::string("the vision pipeline refuses it: ") + e.what();
  }
  if (config.output_dir != config_.output_dir && machine_->Active()) {
    return "campaign '" + machine_->campaign_name() + "' is under way in " + config_.output_dir +
           "; output_dir cannot change now";
  }
  std::string why;
  if (!machine_->Reconfigure(config, &why)) return why;
  config_ = config;
  measurement_ = std::move(measurement);
  return "";
}

void RmcDaemon::Shutdown() {
  if (solve_.valid()) solve_.wait();
  log_.reset();
}

std::string RmcDaemon::StatusLine() const {
  const rmc_lcm::campaign_status_t s = machine_->Status(NowUtime());
  if (s.campaign.empty()) return "idle";
  return s.campaign + ": " + std::to_string(s.measurements_done) + "/" + std::to_string(s.measurements_total) +
         " measurements; " + s.reason;
}

}  // namespace rmc::lab
