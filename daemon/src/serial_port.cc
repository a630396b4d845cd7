// termios serial line: raw mode, poll-based timeouts (serial_port.h).
#include "rmc/lab/serial_port.h"

#include <fcntl.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>

namespace rmc::lab {

namespace {

struct BaudRate {
  int value;
  speed_t constant;
};

constexpr BaudRate kBaudRates[] = {{1200, B1200},     {2400, B2400},     {4800, B4800},   {9600, B9600},
                                   {19200, B19200},   {38400, B38400},   {57600, B57600}, {115200, B115200},
                                   {230400, B230400}, {460800, B460800}, {921600, B921600}};

const BaudRate* FindBaudRate(int value) {
  for (const BaudRate& rate : kBaudRates) {
    if (rate.value == value) return &rate;
  }
  return nullptr;
}

std::string SystemReason() { return std::strerror(errno); }

// Polls `fd` for `events` and, when cancel_fd >= 0, the cancel eventfd; -2 when cancelled.
int PollOnce(int fd, short events, std::chrono::milliseconds timeout, short* revents, int cancel_fd) {
  pollfd entries[2] = {{fd, events, 0}, {cancel_fd, POLLIN, 0}};
  const int count = timeout.count() > 0x7fffffff ? 0x7fffffff : static_cast<int>(timeout.count());
  int ready = 0;
  do {
    ready = ::poll(entries, cancel_fd >= 0 ? 2 : 1, count < 0 ? 0 : count);
  } while (ready < 0 && errno == EINTR);
  *revents = entries[0].revents;
  if (cancel_fd >= 0 && (entries[1].revents & POLLIN) != 0) return -2;
  return ready;
}

}  // namespace

std::string SerialSettings::Describe() const {
  return std::to_string(baud_rate) + " " + std::to_string(data_bits) + parity + std::to_string(stop_bits);
}

std::string SerialSettings::Check() const {
  if (device.empty()) return "device: empty (a path such as /dev/ttyS0)";
  if (FindBaudRate(baud_rate) == nullptr) {
    std::string rates;
    for (const BaudRate& rate : kBaudRates) rates += (rates.empty() ? "" : ", ") + std::to_string(rate.value);
    return "baud_rate: " + std::to_string(baud_rate) + " is not one of " + rates;
  }
  if (data_bits < 5 || data_bits > 8) return "data_bits: " + std::to_string(data_bits) + " is not 5, 6, 7 or 8";
  if (parity != 'N' && parity != 'E' && parity != 'O') {
    return std::string("parity: '") + parity + "' is not N (none), E (even) or O (odd)";
  }
  if (stop_bits != 1 && stop_bits != 2) return "stop_bits: " + std::to_string(stop_bits) + " is not 1 or 2";
  return "";
}

bool ParseFraming(const std::string& framing, SerialSettings* settings, std::string* problem) {
  if (framing.size() != 3 || framing[0] < '5' || framing[0] > '8' ||
      (framing[1] != 'N' && framing[1] != 'E' && framing[1] != 'O') || (framing[2] != '1' && framing[2] != '2')) {
    *problem = "framing '" + framing + "' is not data bits (5-8), parity (N, E, O) and stop bits (1, 2), as in 8N1";
    return false;
  }
  settings->data_bits = framing[0] - '0';
  settings->parity = framing[1];
  settings->stop_bits = framing[2] - '0';
  return true;
}

SerialPort::SerialPort() : cancel_fd_(::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK)) {
  if (cancel_fd_ < 0) throw SerialError("cannot make the serial port's cancel event: " + SystemReason());
}

SerialPort::~SerialPort() {
  Close();
  ::close(cancel_fd_);
}

void SerialPort::Cancel() {
  // The eventfd stays readable (nobody reads it): every later poll sees it too.
  const std::uint64_t one = 1;
  [[maybe_unused]] const ssize_t written = ::write(cancel_fd_, &one, sizeof(one));
}

bool SerialPort::cancelled() const {
  pollfd entry{cancel_fd_, POLLIN, 0};
  return ::poll(&entry, 1, 0) > 0 && (entry.revents & POLLIN) != 0;
}

void SerialPort::Open(const SerialSettings& settings) {
  Close();
  const std::string problem = settings.Check();
  if (!problem.empty()) throw SerialError("serial port settings: " + problem);
  settings_ = settings;
  const std::string name = "serial port '" + settings.device + "'";
  // O_NONBLOCK: open must not wait for a modem's carrier; reads and writes wait in poll instead.
  const int fd = ::open(settings.device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw SerialError("cannot open " + name + ": " + SystemReason());
  auto fail = [&](const std::string& what) {
    const std::string reason = SystemReason();
    ::close(fd);
    throw SerialError("cannot " + what + " " + name + ": " + reason);
  };
  if (!::isatty(fd)) {
    ::close(fd);
    throw SerialError("cannot use " + name + ": it is not a terminal (serial) device");
  }
  // Exclusive: a second program writing to the controller at the same time would garble both.
  if (::ioctl(fd, TIOCEXCL) != 0) fail("lock");
  termios options{};
  if (::tcgetattr(fd, &options) != 0) fail("read the settings of");
  ::cfmakeraw(&options);
  const BaudRate* rate = FindBaudRate(settings.baud_rate);
  ::cfsetispeed(&options, rate->constant);
  ::cfsetospeed(&options, rate->constant);
  options.c_cflag &= ~static_cast<tcflag_t>(CSIZE | PARENB | PARODD | CSTOPB | CRTSCTS);
  const tcflag_t sizes[] = {CS5, CS6, CS7, CS8};
  options.c_cflag |= sizes[settings.data_bits - 5] | CLOCAL | CREAD;
  if (settings.parity != 'N') options.c_cflag |= PARENB;
  if (settings.parity == 'O') options.c_cflag |= PARODD;
  if (settings.stop_bits == 2) options.c_cflag |= CSTOPB;
  // No software flow control either: XON/XOFF bytes would be taken out of the data. RTS/CTS does not work on the
  // C500C (crs-c500c-utils, doc/Serial.rst).
  options.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  options.c_cc[VMIN] = 0;
  options.c_cc[VTIME] = 0;
  if (::tcsetattr(fd, TCSANOW, &options) != 0) fail("configure");
  ::tcflush(fd, TCIOFLUSH);
  fd_ = fd;
}

void SerialPort::Reopen() {
  const SerialSettings settings = settings_;
  Close();
  Open(settings);
}

void SerialPort::Close() {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
}

SerialPort::ReadResult SerialPort::Read(std::chrono::milliseconds timeout, std::size_t max_bytes) {
  ReadResult result;
  if (fd_ < 0) {
    result.status = Status::kDisconnected;
    result.problem = "serial port is not open";
    return result;
  }
  short revents = 0;
  const int ready = PollOnce(fd_, POLLIN, timeout, &revents, cancel_fd_);
  if (ready == -2) {
    result.status = Status::kCancelled;
    return result;
  }
  if (ready < 0) {
    result.status = Status::kDisconnected;
    result.problem = "poll on '" + settings_.device + "': " + SystemReason();
    return result;
  }
  if (ready == 0) return result;  // kTimeout
  // Bytes may still be waiting when the other side has hung up: read them first.
  std::string buffer(max_bytes, '\0');
  ssize_t count = 0;
  do {
    count = ::read(fd_, buffer.data(), buffer.size());
  } while (count < 0 && errno == EINTR);
  if (count > 0) {
    buffer.resize(static_cast<std::size_t>(count));
    result.status = Status::kOk;
    result.bytes = std::move(buffer);
    return result;
  }
  // A terminal in raw mode with VMIN = VTIME = 0 reads 0 bytes both at a hang-up and when poll woke it without
  // data (a pseudo-terminal under load does); only the hang-up flag, or an error other than "try again", tells.
  const bool would_block = count == 0 || errno == EAGAIN || errno == EWOULDBLOCK;
  if (would_block && (revents & (POLLHUP | POLLERR)) == 0) return result;  // kTimeout: woken without data
  result.status = Status::kDisconnected;
  result.problem = "'" + settings_.device + "' " + (count == 0 || would_block ? "hung up" : "failed: " + SystemReason());
  return result;
}

SerialPort::Status SerialPort::Write(std::string_view bytes, std::chrono::milliseconds timeout,
                                     std::string* problem) {
  return WriteWithin(bytes, timeout, true, problem);
}

SerialPort::Status SerialPort::WriteAfterCancel(std::string_view bytes, std::chrono::milliseconds timeout,
                                                std::string* problem) {
  return WriteWithin(bytes, timeout, false, problem);
}

SerialPort::Status SerialPort::WriteWithin(std::string_view bytes, std::chrono::milliseconds timeout,
                                           bool cancellable, std::string* problem) {
  if (cancellable && cancelled()) {
    *problem = "cancelled";
    return Status::kCancelled;
  }
  if (fd_ < 0) {
    *problem = "serial port is not open";
    return Status::kDisconnected;
  }
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!bytes.empty()) {
    const ssize_t count = ::write(fd_, bytes.data(), bytes.size());
    if (count > 0) {
      bytes.remove_prefix(static_cast<std::size_t>(count));
      continue;
    }
    if (count < 0 && errno == EINTR) continue;
    if (count < 0 && errno != EAGAIN && errno != EWOULDBLOCK) {
      *problem = "writing to '" + settings_.device + "': " + SystemReason();
      return Status::kDisconnected;
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      *problem = "'" + settings_.device + "' did not take the bytes within " + std::to_string(timeout.count()) + " ms";
      return Status::kTimeout;
    }
    short revents = 0;
    const int ready = PollOnce(fd_, POLLOUT, left, &revents, cancellable ? cancel_fd_ : -1);
    if (ready == -2) {
      *problem = "cancelled";
      return Status::kCancelled;
    }
    if (ready > 0 && (revents & (POLLHUP | POLLERR)) != 0) {
      *problem = "'" + settings_.device + "' hung up";
      return Status::kDisconnected;
    }
  }
  return Status::kOk;
}

std::size_t SerialPort::DiscardInput(std::size_t max_bytes) {
  std::size_t discarded = 0;
  while (discarded < max_bytes) {
    const ReadResult result = Read(std::chrono::milliseconds(0));
    if (result.status != Status::kOk) return discarded;
    discarded += result.bytes.size();
  }
  return discarded;
}

}  // namespace rmc::lab
