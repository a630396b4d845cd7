#include "text_files.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <utility>

namespace rmc::text_files {

namespace {

// Closes a POSIX file descriptor on every path out of a function.
class FileDescriptor {
 public:
  explicit FileDescriptor(int fd) : fd_(fd) {}
  FileDescriptor(const FileDescriptor&) = delete;
  FileDescriptor& operator=(const FileDescriptor&) = delete;
  ~FileDescriptor() {
    if (fd_ >= 0) ::close(fd_);
  }
  int get() const { return fd_; }
  // Closes now, so that the caller sees a failing close (a write that reached no disk).
  int Close() {
    const int result = ::close(fd_);
    fd_ = -1;
    return result;
  }

 private:
  int fd_;
};

bool WriteAll(int fd, const std::string& text) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t count = ::write(fd, text.data() + done, text.size() - done);
    if (count < 0 && errno == EINTR) continue;
    if (count < 0) return false;
    if (count == 0) {
      errno = EIO;  // a write of nothing with no error: treat it as one, or the caller would see errno 0
      return false;
    }
    done += static_cast<std::size_t>(count);
  }
  return true;
}

// Creates a new file next to `path` (so that rename stays within one file system) and returns its name. O_EXCL
// and a per-process counter keep two writers, or a leftover of a crash, from sharing a temporary file.
std::string CreateTemporaryBeside(const std::string& noun, const std::string& path, int* fd) {
  static std::atomic<unsigned> counter{0};
  for (int attempt = 0; attempt < 100; ++attempt) {
    const std::string name =
        path + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter.fetch_add(1));
    *fd = ::open(name.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (*fd >= 0) return name;
    const int error = errno;
    if (error != EEXIST) {
      FailSave(noun, path, "cannot create temporary file '" + name + "': " + std::strerror(error));
    }
  }
  FailSave(noun, path, "cannot find a free temporary file name beside it");
}

// Makes the rename itself durable. Best effort: the file is complete whether or not this succeeds.
void SyncFolderOf(const std::string& path) {
  std::string folder = std::filesystem::path(path).parent_path().string();
  if (folder.empty()) folder = ".";
  const FileDescriptor directory(::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC));
  if (directory.get() >= 0) ::fsync(directory.get());
}

}  // namespace

FileReadError::FileReadError(std::string problem, std::string reason)
    : std::runtime_error(reason.empty() ? problem : problem + ": " + reason),
      problem_(std::move(problem)),
      reason_(std::move(reason)) {}

std::string ReadWholeFile(const std::string& path, const std::string& noun, std::size_t max_bytes) {
  const FileDescriptor file(::open(path.c_str(), O_RDONLY | O_CLOEXEC));
  if (file.get() < 0) {
    const int error = errno;
    throw FileReadError("cannot be opened", std::strerror(error));
  }
  struct stat status {};
  if (::fstat(file.get(), &status) == 0 && S_ISDIR(status.st_mode)) {
    throw FileReadError("is a directory, not a " + noun, "");
  }
  std::string text;
  char buffer[65536];
  for (;;) {
    const ssize_t count = ::read(file.get(), buffer, sizeof buffer);
    if (count < 0 && errno == EINTR) continue;
    if (count < 0) {
      const int error = errno;
      throw FileReadError("cannot be read", std::strerror(error));
    }
    if (count == 0) break;
    text.append(buffer, static_cast<std::size_t>(count));
    if (text.size() > max_bytes) {
      throw FileReadError("is larger than " + std::to_string(max_bytes >> 20) + " MiB, not a " + noun, "");
    }
  }
  return text;
}

void FailSave(const std::string& noun, const std::string& path, const std::string& problem) {
  throw std::runtime_error("cannot save " + noun + " '" + path + "': " + problem);
}

void SaveTextAtomically(const std::string& noun, const std::string& text, const std::string& path) {
  int raw_fd = -1;
  const std::string temporary = CreateTemporaryBeside(noun, path, &raw_fd);
  FileDescriptor file(raw_fd);
  // fsync before rename: otherwise a crash soon after could leave the new name on an empty file.
  int error = 0;
  if (!WriteAll(file.get(), text) || ::fsync(file.get()) != 0) error = errno;
  if (file.Close() != 0 && error == 0) error = errno;
  if (error != 0) {
    ::unlink(temporary.c_str());
    FailSave(noun, path, "cannot write temporary file '" + temporary + "': " + std::strerror(error));
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    const int rename_error = errno;
    ::unlink(temporary.c_str());
    FailSave(noun, path, std::string("cannot rename '") + temporary + "' to it: " + std::strerror(rename_error));
  }
  SyncFolderOf(path);
}

std::string FormatNumber(double value) {
  char buffer[64];
  const std::to_chars_result result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

}  // namespace rmc::text_files
