// tools/library_logs.h: what Ceres logs through glog reaches the user only as the tool's own one-line messages,
// and glog writes no log files. Before it, Ceres's errors came raw on stderr after "WARNING: Logging before
// InitGoogleLogging() is written to STDERR" (issue 12).
#include "../tools/library_logs.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

namespace rmc {
namespace {

namespace fs = std::filesystem;

TEST(LibraryLogsTest, ErrorsAreOneLineOfTheToolAndNothingElseIsPrintedOrWritten) {
  const fs::path folder = fs::temp_directory_path() / ("rmc-test-glog-" + std::to_string(::getpid()));
  fs::remove_all(folder);
  fs::create_directories(folder);
  FLAGS_log_dir = folder.string();  // where glog's defaults would write rmc-test.INFO, .WARNING, ...

  cli::RouteLibraryLogs("rmc-test");
  cli::RouteLibraryLogs("rmc-again");  // once per process: the first name stays
  ::testing::internal::CaptureStderr();
  LOG(INFO) << "Iteration 3: cost 1.2e+01";
  LOG(WARNING) << "Residual block is rank deficient";
  LOG(ERROR) << "Terminating: Number of consecutive invalid steps more than 5\nline 2\nline 3";
  LOG(ERROR) << "one line";
  const std::string err = ::testing::internal::GetCapturedStderr();

  EXPECT_EQ(err,
            "rmc-test: Ceres: Terminating: Number of consecutive invalid steps more than 5 (2 more lines left out)\n"
            "rmc-test: Ceres: one line\n");
  EXPECT_TRUE(fs::is_empty(folder)) << "glog wrote a log file into " << folder;
  fs::remove_all(folder);
}

}  // namespace
}  // namespace rmc
