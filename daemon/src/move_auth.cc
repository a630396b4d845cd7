// Keys, tags and session ids for moving the arm (move_auth.h).
#include "rmc/lab/move_auth.h"

#include <fcntl.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <unistd.h>

#include <openssl/crypto.h>
#include <openssl/evp.h>
#include <openssl/hmac.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <vector>

namespace rmc::lab {

namespace {

void FillRandom(uint8_t* bytes, std::size_t size) {
  std::size_t done = 0;
  while (done < size) {
    const ssize_t got = ::getrandom(bytes + done, size - done, 0);
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) throw std::runtime_error(std::string("getrandom: ") + std::strerror(errno));
    done += static_cast<std::size_t>(got);
  }
}

int HexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// The message encoded with its tag zeroed: what the tag covers.
template <typename Message>
AuthTag TagOf(Message message, const AuthKey& key) {
  for (auto& byte : message.auth_tag) byte = 0;
  std::vector<uint8_t> bytes(static_cast<std::size_t>(message.getEncodedSize()));
  message.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  return Hmac(key, bytes.data(), bytes.size());
}

template <typename Message>
bool SameTag(const Message& message, const AuthTag& expected) {
  static_assert(sizeof(message.auth_tag) == sizeof(AuthTag), "auth_tag is 32 bytes");
  // Constant time: how much of a forged tag is right must not show in how long the check takes.
  return CRYPTO_memcmp(message.auth_tag, expected.data(), expected.size()) == 0;
}

template <typename Message>
void SetTag(Message& message, const AuthTag& tag) {
  for (std::size_t i = 0; i < tag.size(); ++i) message.auth_tag[i] = static_cast<int8_t>(tag[i]);
}

}  // namespace

AuthKey LoadAuthKey(const std::string& path) {
  // Opened once and checked on the open file (fstat), so the file checked is the file read; never through a link.
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
  if (fd < 0) throw AuthKeyError(path + ": cannot read the key file: " + std::strerror(errno));
  struct stat info {};
  std::string text;
  const bool stated = ::fstat(fd, &info) == 0;
  if (stated && S_ISREG(info.st_mode) && info.st_size <= 4096) {
    char buffer[4097];
    const ssize_t got = ::read(fd, buffer, sizeof(buffer));
    if (got > 0) text.assign(buffer, static_cast<std::size_t>(got));
  }
  ::close(fd);
  if (!stated || !S_ISREG(info.st_mode)) throw AuthKeyError(path + ": the key file is not a regular file");
  // Readable by others, or writable by anybody but its owner: then anybody may sign, or put their own key there.
  if ((info.st_mode & (S_IRWXO | S_IWGRP)) != 0) {
    char mode[8];
    std::snprintf(mode, sizeof(mode), "%03o", static_cast<unsigned>(info.st_mode & 0777));
    throw AuthKeyError(path + ": the key file is open to others (mode " + mode +
                       "); chmod 0640 (or 0600) it");
  }
  std::string line = text.substr(0, text.find('\n'));
  const std::string rest = text.find('\n') == std::string::npos ? "" : text.substr(text.find('\n') + 1);
  if (rest.find_first_not_of("\r\n") != std::string::npos) {
    throw AuthKeyError(path + ":2: the key file holds more than one line");
  }
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line.empty()) throw AuthKeyError(path + ": the key file is empty");
  if (line.size() != 2 * kAuthKeyBytes) {
    throw AuthKeyError(path + ":1: the key must be " + std::to_string(2 * kAuthKeyBytes) +
                       " hexadecimal digits (32 bytes), got " + std::to_string(line.size()) + " characters");
  }
  AuthKey key{};
  for (std::size_t i = 0; i < kAuthKeyBytes; ++i) {
    const int high = HexValue(line[2 * i]);
    const int low = HexValue(line[2 * i + 1]);
    if (high < 0 || low < 0) throw AuthKeyError(path + ":1: the key holds a character that is not hexadecimal");
    key[i] = static_cast<uint8_t>(high * 16 + low);
  }
  if (std::all_of(key.begin(), key.end(), [](uint8_t byte) { return byte == 0; })) {
    throw AuthKeyError(path + ":1: the key is all zero: make one with a465-bridge --new-key");
  }
  return key;
}

void WriteNewAuthKey(const std::string& path) {
  AuthKey key{};
  FillRandom(key.data(), key.size());
  static const char kDigits[] = "0123456789abcdef";
  std::string text;
  for (uint8_t byte : key) {
    text += kDigits[byte >> 4];
    text += kDigits[byte & 15];
  }
  text += "\n";
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0640);
  if (fd < 0) throw AuthKeyError(path + ": cannot create the key file: " + std::strerror(errno));
  const bool written = ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size());
  const bool closed = ::close(fd) == 0;
  if (!written || !closed) {
    ::unlink(path.c_str());
    throw AuthKeyError(path + ": cannot write the key file");
  }
}

AuthTag Hmac(const AuthKey& key, const uint8_t* bytes, std::size_t size) {
  AuthTag tag{};
  unsigned int length = 0;
  if (HMAC(EVP_sha256(), key.data(), static_cast<int>(key.size()), bytes, size, tag.data(), &length) == nullptr ||
      length != tag.size()) {
    throw std::runtime_error("HMAC-SHA256 failed (OpenSSL)");
  }
  return tag;
}

void SignMoveCommand(rmc_lcm::move_command_t& command, const AuthKey& key) { SetTag(command, TagOf(command, key)); }

bool VerifyMoveCommand(const rmc_lcm::move_command_t& command, const AuthKey& key) {
  return SameTag(command, TagOf(command, key));
}

void SignBridgeSession(rmc_lcm::bridge_session_t& session, const AuthKey& key) { SetTag(session, TagOf(session, key)); }

bool VerifyBridgeSession(const rmc_lcm::bridge_session_t& session, const AuthKey& key) {
  return SameTag(session, TagOf(session, key));
}

int64_t RandomSessionId() {
  uint64_t value = 0;
  while (value == 0) {
    FillRandom(reinterpret_cast<uint8_t*>(&value), sizeof(value));
    value &= 0x7fffffffffffffffULL;
  }
  return static_cast<int64_t>(value);
}

}  // namespace rmc::lab
