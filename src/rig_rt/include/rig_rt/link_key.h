// The rig link's shared secret (protocol v2, rig_rt/doc/protocol.md): 32 random bytes in
// a file of their own, mode 0600. The key id, the first 4 bytes of SHA-256(key), names the key
// on the wire and in diagnostics; the key itself is never printed or logged. libsodium.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace rig_rt {

constexpr std::size_t kKeyBytes = 32;   // [bytes]
constexpr std::size_t kKeyIdBytes = 4;  // [bytes]
using KeyId = std::array<std::uint8_t, kKeyIdBytes>;

// A failure to load, check or write a key file; the message names the file and what is wrong
// (never the key).
class KeyError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Initialises libsodium once (thread-safe); throws KeyError when it cannot.
void initCrypto();

constexpr std::size_t kHmacStateBytes = 208;  // sizeof(crypto_auth_hmacsha256_state)

struct LinkKey {
  std::array<std::uint8_t, kKeyBytes> bytes{};
  KeyId id{};  // first 4 bytes of SHA-256(bytes)
  // HMAC-SHA-256 state after the key (inner and outer pad absorbed), copied per packet so that
  // each MAC costs 3 SHA-256 blocks instead of 5; the same tag as crypto_auth_hmacsha256.
  alignas(8) std::array<std::uint8_t, kHmacStateBytes> hmac{};
};

// The key from 32 bytes (computes its id).
LinkKey makeKey(const std::uint8_t* bytes);
// A key of 32 fresh random bytes, in memory only (tests, benchmarks; generateKeyFile).
LinkKey randomKey();
// 8 lower-case hex digits, the key id as on the wire (byte 0 first).
std::string toHex(const KeyId& id);

// Loads a key file: exactly 32 bytes, a regular file, no permission bits for group or others
// (mode 0600 or 0400). Throws KeyError naming the path and the problem.
LinkKey loadKeyFile(const std::string& path);
// Writes 32 fresh random bytes (libsodium randombytes_buf) to path with mode 0600, atomically
// (a temporary file in the same directory, renamed). Returns the key. Throws KeyError.
LinkKey generateKeyFile(const std::string& path);

// A uniformly random 64-bit value, never 0 (session ids and challenges; 0 means "none").
std::uint64_t randomNonZero64();

}  // namespace rig_rt
