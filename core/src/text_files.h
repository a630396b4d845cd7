// Whole-file reading, atomic file writing and number text, shared by the readers and writers of robot files,
// campaign plans and campaign files (core/src/robot_file.cc, campaign_plan.cc, campaign_file.cc). Private to the
// core library.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>

namespace rmc::text_files {

// Why a file could not be read. what() is "problem: reason", ready for a reader's "FILE:1: (file): ..." message.
class FileReadError : public std::runtime_error {
 public:
  FileReadError(std::string problem, std::string reason);
  // "cannot be opened", "is a directory, not a robot file", ...
  const std::string& problem() const { return problem_; }
  // The system's word on it (strerror), or "" when there is none.
  const std::string& reason() const { return reason_; }

 private:
  std::string problem_;
  std::string reason_;
};

// The whole content of `path`. `noun` names what the file should be ("robot file"), for the messages. Files over
// `max_bytes` are refused, so that a mistaken path such as /dev/zero does not read forever. Throws FileReadError.
std::string ReadWholeFile(const std::string& path, const std::string& noun, std::size_t max_bytes);

// ReadWholeFile with its failure thrown as the format's own `Error`: "PATH:1: (file): problem: reason", the first
// line of every reader's messages.
template <typename Error>
std::string ReadWholeFileOrThrow(const std::string& path, const std::string& noun, std::size_t max_bytes) {
  try {
    return ReadWholeFile(path, noun, max_bytes);
  } catch (const FileReadError& error) {
    throw Error(path + ":1: (file): " + error.what());
  }
}

// Throws std::runtime_error("cannot save NOUN 'PATH': PROBLEM"), the one message shape of every failed save.
[[noreturn]] void FailSave(const std::string& noun, const std::string& path, const std::string& problem);

// Replaces `path` with `text` atomically: a reader sees the old file or the whole new one, never a part, and a
// failed save leaves the old file and no temporary file behind. Throws through FailSave.
void SaveTextAtomically(const std::string& noun, const std::string& text, const std::string& path);

// The shortest decimal text that reads back (std::from_chars) as exactly `value`; independent of the locale.
std::string FormatNumber(double value);

}  // namespace rmc::text_files
