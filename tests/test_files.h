// Shared helpers of the test programs that read and write files: a fresh folder for every test, and writing and
// reading whole files in it. (Not test_*.cc: tests/CMakeLists.txt builds each of those as a program.)
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <ios>
#include <sstream>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

namespace rmc::testing {

// A folder of its own for every test, so that tests run in parallel by ctest do not share files. It is made
// empty before the test and removed after it.
class FolderTest : public ::testing::Test {
 protected:
  // prefix: the start of the folder's name, naming the test program ("rmc_test_robot_file_"); the process id and
  // the test's name follow.
  explicit FolderTest(std::string prefix) : prefix_(std::move(prefix)) {}

  void SetUp() override {
    const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
    folder_ = std::filesystem::path(::testing::TempDir()) /
              (prefix_ + std::to_string(::getpid()) + "_" + info->test_suite_name() + "_" + info->name());
    std::filesystem::remove_all(folder_);
    std::filesystem::create_directories(folder_);
  }
  void TearDown() override {
    std::error_code ignored;
    std::filesystem::remove_all(folder_, ignored);
  }

  // The path of `name` in the folder.
  std::string Path(const std::string& name) const { return (folder_ / name).string(); }

  // Writes `text` to `file_name` in the folder, byte for byte; returns its path.
  std::string Write(const std::string& file_name, const std::string& text) const {
    const std::filesystem::path path = folder_ / file_name;
    std::ofstream(path, std::ios::binary) << text;
    return path.string();
  }

  // The whole content of the file at `path`, byte for byte ("" when it cannot be read).
  std::string Read(const std::string& path) const {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
  }

  // The names of what the folder holds, to check that a save leaves nothing else behind.
  std::vector<std::string> FolderEntries() const {
    std::vector<std::string> names;
    for (const std::filesystem::directory_entry& entry : std::filesystem::directory_iterator(folder_)) {
      names.push_back(entry.path().filename().string());
    }
    return names;
  }

  std::filesystem::path folder_;

 private:
  std::string prefix_;
};

}  // namespace rmc::testing
