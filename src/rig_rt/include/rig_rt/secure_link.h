// One end of the rig link (the driver's and the rig's, the same code): seals outgoing packets
// and checks incoming ones, for protocol v2 (the default, with a key) or v1 (only with
// allow_unauthenticated and no key). Counts every datagram it drops, by reason. Pure logic: no
// clock, no socket, no allocation; randomness from libsodium. Rules (rig_rt/doc/protocol.md,
// "Version 2"):
// - v2: a packet is accepted only with a valid MAC under our key and, in the peer session we
//   accepted, a counter above the newest accepted one (SequenceTracker kMonotonic64; its
//   64-packet history only classifies what is dropped: duplicate, late, lost).
// - A packet of another peer session (a restarted peer, or the first one) opens that session
//   only if its echo field equals our current challenge: a random value that we renew every
//   time we accept a session, so it was issued after every session accepted before, and no
//   packet captured earlier can carry it. Anything else is dropped (stale session) and only
//   lends its challenge to our next echo, so that the peer can prove itself in turn.
// - v1: CRC and the 32-bit sequence with its resync rule (3 packets in a row far behind).
// - A v1 packet at a v2 endpoint, or a v2 packet at a v1 endpoint, is dropped and counted.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

#include "rig_rt/link_key.h"
#include "rig_rt/protocol.h"
#include "rig_rt/sequence_tracker.h"

namespace rig_rt {

struct LinkConfig {
  std::optional<LinkKey> key;          // protocol v2 when set
  bool allow_unauthenticated = false;  // protocol v1 (no key): required to run without a key
};

// From the two parameters key_file and allow_unauthenticated: the key file loaded and checked
// (loadKeyFile), or v1 when allowed. Throws KeyError naming the problem: no key file and
// v1 not allowed, both given, or a bad key file.
LinkConfig linkConfigFrom(const std::string& key_file, bool allow_unauthenticated);
// Throws KeyError when neither a key nor allow_unauthenticated is set.
void validate(const LinkConfig& c);

struct LinkStats {
  std::uint64_t accepted = 0;    // newest packets of the accepted session
  std::uint64_t not_newest = 0;  // authentic, but a duplicate or older than the newest
  std::uint64_t wrong_size = 0, wrong_magic = 0, wrong_version = 0, bad_crc = 0;
  std::uint64_t unauthenticated = 0;  // v1 packets at a v2 endpoint
  std::uint64_t wrong_key = 0;        // v2 packets under another key id
  std::uint64_t bad_mac = 0;          // our key id, but the MAC does not verify
  std::uint64_t stale_session = 0;    // authentic, of a session that did not prove freshness
  std::uint64_t sessions = 0;         // peer sessions opened (v2) or resyncs (v1)
  KeyId last_wrong_key{};             // key id of the newest wrong-key packet

  // Every drop for failing authentication (unauthenticated + wrong_key + bad_mac).
  std::uint64_t authFailures() const { return unauthenticated + wrong_key + bad_mac; }
  void count(DecodeStatus s);  // the counter of a failed decode
};

class LinkEndpoint {
 public:
  // Validates c (throws KeyError). rx is what this end receives.
  enum class Receives { kMeasurements, kCommands };
  LinkEndpoint(const LinkConfig& c, Receives rx);

  enum class Verdict {
    kAccepted,   // use it
    kNotNewest,  // authentic (valid MAC / CRC) but a duplicate, old, or of a stale session
    kRejected,   // not authentic or malformed
  };
  // Checks one datagram; out (and the echo state) change only for kAccepted (and, for the echo,
  // an authentic packet of a stale session).
  Verdict receive(const std::uint8_t* data, std::size_t n, MeasurementPacket& out);
  Verdict receive(const std::uint8_t* data, std::size_t n, CommandPacket& out);
  // How the datagram decodes (kOk: it authenticates, by MAC or CRC), without any state change
  // or count.
  DecodeStatus check(const std::uint8_t* data, std::size_t n) const;
  bool authentic(const std::uint8_t* data, std::size_t n) const {
    return check(data, n) == DecodeStatus::kOk;
  }

  // Seals the next packet: sets p.sequence (the low 32 bits of the counter), writes
  // packetSize() bytes to out and returns that size.
  std::size_t seal(MeasurementPacket& p, std::uint8_t* out);
  std::size_t seal(CommandPacket& p, std::uint8_t* out);
  std::size_t packetSize() const;  // of the packets this end sends

  bool authenticated() const { return key_.has_value(); }  // v2
  int version() const { return authenticated() ? 2 : 1; }
  std::string keyId() const { return key_ ? toHex(key_->id) : std::string("none"); }
  // "authentication failed (key id X vs Y)" for the newest wrong-key packet (X ours), or
  // "authentication failed (bad MAC)", or "" when none was dropped.
  std::string authError() const;

  const LinkStats& stats() const { return stats_; }
  const SequenceTracker& sequence() const { return seq_; }
  bool hasPeerSession() const { return have_peer_; }
  std::uint64_t session() const { return session_; }
  std::uint64_t peerSession() const { return peer_session_; }

 private:
  template <class P>
  Verdict receiveImpl(const std::uint8_t* data, std::size_t n, P& out);
  template <class P>
  std::size_t sealImpl(P& p, std::uint8_t* out);

  std::optional<LinkKey> key_;
  Receives rx_;
  SequenceTracker seq_;
  LinkStats stats_;
  std::uint64_t session_ = 0, counter_ = 0;  // ours
  std::uint64_t challenge_ = 0;              // ours to the peer, renewed per accepted session
  std::uint64_t echo_ = 0;                   // the peer's newest challenge
  bool have_peer_ = false;
  std::uint64_t peer_session_ = 0;
};

}  // namespace rig_rt
