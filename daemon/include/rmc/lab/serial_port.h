// A serial line (termios) in raw mode: open by device path with a baud rate and framing, reads and writes with
// timeouts through poll, and reopening after the line went away (a USB adapter unplugged, a pseudo-terminal whose
// other side closed). No protocol here: bytes in, bytes out.
#pragma once

#include <chrono>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

namespace rmc::lab {

struct SerialSettings {
  std::string device;      // "/dev/ttyS0", "/dev/ttyUSB0", or a symbolic link to one
  int baud_rate = 57600;   // the C500C's front port default
  int data_bits = 8;       // 5..8
  char parity = 'N';       // 'N' none, 'E' even, 'O' odd
  int stop_bits = 1;       // 1 or 2

  // "57600 8N1"
  std::string Describe() const;
  // Empty when usable; otherwise which field is wrong and why.
  std::string Check() const;
};

// Reads a framing such as "8N1" into data bits, parity and stop bits; false (and *problem) if it does not read.
bool ParseFraming(const std::string& framing, SerialSettings* settings, std::string* problem);

// Opening or configuring the line failed; what() names the device and the system's reason.
class SerialError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The byte line the controller session talks over: the serial port, or a test's scripted controller. Read and
// Write wait in poll, never longer than their timeout, and return kCancelled at once, now and ever after, once
// Cancel() was called from any thread (a465-bridge's SIGTERM: every wait on the line ends within milliseconds).
class SerialLink {
 public:
  enum class Status { kOk, kTimeout, kDisconnected, kCancelled };
  struct ReadResult {
    Status status = Status::kTimeout;
    std::string bytes;    // kOk: what arrived (at least one byte)
    std::string problem;  // kDisconnected: why
  };

  virtual ~SerialLink() = default;

  // Opens (or opens again) the line. Throws SerialError.
  virtual void Open(const SerialSettings& settings) = 0;
  virtual bool is_open() const = 0;
  // Waits up to `timeout` for bytes and returns what is there (up to max_bytes). kDisconnected when the line has
  // gone (hang-up, I/O error, or not open).
  virtual ReadResult Read(std::chrono::milliseconds timeout, std::size_t max_bytes = 4096) = 0;
  // Writes all of `bytes` within `timeout`. kTimeout when the line would not take them in time.
  virtual Status Write(std::string_view bytes, std::chrono::milliseconds timeout, std::string* problem) = 0;
  // Write that ignores Cancel(): only for the halt on the way out, within its own short timeout.
  virtual Status WriteAfterCancel(std::string_view bytes, std::chrono::milliseconds timeout, std::string* problem) = 0;
  // Drops bytes received but not yet read, at most `max_bytes` of them (a line that never stops sending must not hold
  // the caller); returns how many there were.
  virtual std::size_t DiscardInput(std::size_t max_bytes = 1 << 16) = 0;
  // From any thread.
  virtual void Cancel() = 0;
  virtual bool cancelled() const = 0;
};

class SerialPort : public SerialLink {
 public:
  SerialPort();
  ~SerialPort() override;
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;

  // Opens and configures the line (raw, no flow control, exclusive); discards whatever was pending on it.
  // Throws SerialError.
  void Open(const SerialSettings& settings) override;
  // Closes and opens again with the same settings. Throws SerialError.
  void Reopen();
  void Close();
  bool is_open() const override { return fd_ >= 0; }
  const SerialSettings& settings() const { return settings_; }

  ReadResult Read(std::chrono::milliseconds timeout, std::size_t max_bytes = 4096) override;
  Status Write(std::string_view bytes, std::chrono::milliseconds timeout, std::string* problem) override;
  Status WriteAfterCancel(std::string_view bytes, std::chrono::milliseconds timeout, std::string* problem) override;
  std::size_t DiscardInput(std::size_t max_bytes = 1 << 16) override;
  void Cancel() override;
  bool cancelled() const override;

 private:
  Status WriteWithin(std::string_view bytes, std::chrono::milliseconds timeout, bool cancellable,
                     std::string* problem);

  SerialSettings settings_;
  int fd_ = -1;
  int cancel_fd_ = -1;  // an eventfd, readable once Cancel() was called
};

}  // namespace rmc::lab
