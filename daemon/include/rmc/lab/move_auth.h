// Who may move the arm: a key shared by a465-bridge and rmcd, an HMAC-SHA256 over every move_command_t and every
// bridge_session_t, and random session ids (docs/a465-protocol.md, "Safety", for the threat model). LCM itself
// authenticates nobody: anybody on the lab network can publish on any channel.
#pragma once

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "rmc_lcm/bridge_session_t.hpp"
#include "rmc_lcm/move_command_t.hpp"

namespace rmc::lab {

inline constexpr std::size_t kAuthKeyBytes = 32;
using AuthKey = std::array<uint8_t, kAuthKeyBytes>;
using AuthTag = std::array<uint8_t, 32>;

// A key file that cannot be used; what() names the file and the problem.
class AuthKeyError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The key file: 64 hexadecimal digits (32 bytes) on one line. Refused when missing, of another form, or readable or
// writable by others than its owner and group (a key anybody on the host can read authenticates nobody).
AuthKey LoadAuthKey(const std::string& path);
// Writes a new random key to `path` (mode 0640), refusing to replace an existing file.
void WriteNewAuthKey(const std::string& path);

// HMAC-SHA256 of `bytes` with `key` (RFC 2104 / FIPS 198-1, by OpenSSL).
AuthTag Hmac(const AuthKey& key, const uint8_t* bytes, std::size_t size);

// Sets auth_tag: the HMAC of the message encoded with auth_tag all zero.
void SignMoveCommand(rmc_lcm::move_command_t& command, const AuthKey& key);
bool VerifyMoveCommand(const rmc_lcm::move_command_t& command, const AuthKey& key);
void SignBridgeSession(rmc_lcm::bridge_session_t& session, const AuthKey& key);
bool VerifyBridgeSession(const rmc_lcm::bridge_session_t& session, const AuthKey& key);

// A random positive 63-bit id from the kernel's generator (getrandom).
int64_t RandomSessionId();

}  // namespace rmc::lab
