// What the libraries rmc uses log, kept from the user's terminal (docs/cli.md, "Messages"). Ceres logs through glog;
// uninitialised, glog writes each message raw on stderr after "WARNING: Logging before InitGoogleLogging() is
// written to STDERR", and initialised as its defaults have it, it writes log files into /tmp. A tool's stderr is
// for the tool's own messages, one line each, and a tool leaves no files it was not asked for.
// Header-only, like cli_common.h; for the tools and, the same way, rmcd.
#pragma once

#include <cstddef>
#include <iostream>
#include <mutex>
#include <string>

#include <glog/logging.h>

namespace rmc::cli {

// Ceres's errors (a solver or covariance failure it reports itself) reach the user as one line
// "PROGRAM: Ceres: first line of the message", with how many lines were left out; its warnings and information
// are about conditions the tool detects and reports on its own terms (a rank-deficient Jacobian, a failed linear
// solve: the solve's result and rmc's checks say what they mean), so they are dropped.
class LibraryLogSink : public google::LogSink {
 public:
  explicit LibraryLogSink(std::string program) : program_(std::move(program)) {}

  void send(google::LogSeverity severity, const char* /*full_filename*/, const char* /*base_filename*/,
            int /*line*/, const google::LogMessageTime& /*time*/, const char* message,
            std::size_t message_len) override {
    if (severity < google::GLOG_ERROR) return;
    const std::string text(message, message_len);
    const std::size_t newline = text.find('\n');
    std::size_t more = 0;
    for (std::size_t at = newline; at != std::string::npos; at = text.find('\n', at + 1)) ++more;
    const std::lock_guard<std::mutex> lock(mutex_);
    std::cerr << program_ << ": Ceres: " << text.substr(0, newline)
              << (more > 0 ? " (" + std::to_string(more) + " more lines left out)" : std::string()) << "\n";
  }

 private:
  std::string program_;
  std::mutex mutex_;
};

// Initialises glog once per process, as `program` (the tool's name, "rmc-solve"): no log files, nothing raw on
// stderr, errors through LibraryLogSink. Call it first in main, before any library can log.
inline void RouteLibraryLogs(const std::string& program) {
  static LibraryLogSink* sink = nullptr;  // glog keeps a pointer for the life of the process
  if (sink != nullptr) return;
  static const std::string name = program;  // InitGoogleLogging keeps the pointer too
  if (!google::IsGoogleLoggingInitialized()) google::InitGoogleLogging(name.c_str());
  FLAGS_logtostderr = false;
  FLAGS_alsologtostderr = false;
  FLAGS_stderrthreshold = google::NUM_SEVERITIES;  // no severity is copied to stderr raw
  for (int severity = 0; severity < google::NUM_SEVERITIES; ++severity) {
    google::SetLogDestination(severity, "");  // "": no log file for this severity
  }
  sink = new LibraryLogSink(program);
  google::AddLogSink(sink);
}

}  // namespace rmc::cli
