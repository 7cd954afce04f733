// Protocol v2: the MAC test vectors (bytes and tags computed independently with Python's
// struct/hmac/hashlib, written in rig_rt/doc/protocol.md), every single-byte flip rejected,
// the counter window's edges, session changes and their freshness proof (a replay of an earlier
// session cannot open a session), v1/v2 mixing, and the endpoint handshake after restarts.
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "rig_rt/secure_link.h"

using namespace rig_rt;
using Bytes = std::vector<std::uint8_t>;
using V = LinkEndpoint::Verdict;

namespace {
Bytes fromHex(const std::string& h) {
  Bytes b;
  for (std::size_t i = 0; i + 1 < h.size(); i += 2)
    b.push_back(static_cast<std::uint8_t>(std::stoul(h.substr(i, 2), nullptr, 16)));
  return b;
}
LinkKey testKey(std::uint8_t base = 0) {
  std::uint8_t b[32];
  for (int i = 0; i < 32; ++i) b[i] = static_cast<std::uint8_t>(base + i);
  return makeKey(b);
}
LinkConfig v2(std::uint8_t base = 0) {
  LinkConfig c;
  c.key = testKey(base);
  return c;
}
LinkConfig v1() {
  LinkConfig c;
  c.allow_unauthenticated = true;
  return c;
}

// doc/protocol.md, test vectors (Python: struct.pack + hmac.new(key, msg, sha256).digest()[:16]).
const char* kCmdVector =
    "5452474302000100630dcd29efcdab896745230101000000000000001111111111111111222222222222222240"
    "420f0000000000983a0000fb8d6f890729e3682d4af65b5d351041";
const char* kMeasVector =
    "5452474d02000400630dcd291032547698badcfe070000000000000033333333333333331111111111111111a0"
    "2526000000000090d00300cd0bac3f206cfbff983a00000100000040420f00000000000f3a393fd7445f52302"
    "6f18f6c2d668e";

// A pair of endpoints talking to each other (the PC and the rig).
struct Pair {
  LinkEndpoint pc{v2(), LinkEndpoint::Receives::kMeasurements};
  LinkEndpoint rig{v2(), LinkEndpoint::Receives::kCommands};
  Bytes command(std::uint64_t hb = 1) {
    CommandPacket c;
    c.heartbeat = hb;
    Bytes b(kMaxPacketSize);
    b.resize(pc.seal(c, b.data()));
    return b;
  }
  Bytes measurement(std::int32_t enc = 0) {
    MeasurementPacket m;
    m.encoder_counts = enc;
    Bytes b(kMaxPacketSize);
    b.resize(rig.seal(m, b.data()));
    return b;
  }
  V toRig(const Bytes& b) {
    CommandPacket c;
    return rig.receive(b.data(), b.size(), c);
  }
  V toPc(const Bytes& b) {
    MeasurementPacket m;
    return pc.receive(b.data(), b.size(), m);
  }
  // Packets both ways until both accept (the handshake); returns the exchanges needed.
  int handshake() {
    for (int i = 1; i <= 4; ++i) {
      const bool a = toPc(measurement()) == V::kAccepted;
      const bool b = toRig(command()) == V::kAccepted;
      if (a && b) return i;
    }
    return -1;
  }
};
}  // namespace

TEST(ProtocolV2, EncodesTheTestVectors) {
  const LinkKey k = testKey();
  AuthFields a;
  a.key_id = k.id;
  a.session = 0x0123456789abcdefULL;
  a.counter = 1;
  a.challenge = 0x1111111111111111ULL;
  a.echo = 0x2222222222222222ULL;
  CommandPacket c;
  c.flags = kFlagArm;
  c.heartbeat = 1000000;
  c.servo_pulse = 15000;
  std::uint8_t b[kCommandSizeV2];
  encodeV2(c, a, k, b);
  EXPECT_EQ(Bytes(b, b + sizeof b), fromHex(kCmdVector));

  AuthFields m;
  m.key_id = k.id;
  m.session = 0xfedcba9876543210ULL;
  m.counter = 7;
  m.challenge = 0x3333333333333333ULL;
  m.echo = 0x1111111111111111ULL;
  MeasurementPacket p;
  p.status = kStatusArmed;
  p.controller_time_us = 2500000;
  p.encoder_counts = 250000;
  p.psi1_raw = 3021;
  p.psi2_raw = 16300;
  p.belt_speed_um_s = -300000;
  p.servo_pulse = 15000;
  p.last_command_sequence = 1;
  p.last_command_heartbeat = 1000000;
  std::uint8_t q[kMeasurementSizeV2];
  encodeV2(p, m, k, q);
  EXPECT_EQ(Bytes(q, q + sizeof q), fromHex(kMeasVector));
}

TEST(ProtocolV2, DecodesTheTestVectors) {
  const Bytes b = fromHex(kCmdVector);
  CommandPacket c;
  AuthFields a;
  ASSERT_EQ(decodeV2(b.data(), b.size(), testKey(), c, a), DecodeStatus::kOk);
  EXPECT_EQ(c.flags, kFlagArm);
  EXPECT_EQ(c.heartbeat, 1000000u);
  EXPECT_EQ(c.servo_pulse, 15000u);
  EXPECT_EQ(c.sequence, 1u);
  EXPECT_EQ(a.session, 0x0123456789abcdefULL);
  EXPECT_EQ(a.echo, 0x2222222222222222ULL);
  const Bytes m = fromHex(kMeasVector);
  MeasurementPacket p;
  ASSERT_EQ(decodeV2(m.data(), m.size(), testKey(), p, a), DecodeStatus::kOk);
  EXPECT_EQ(p.belt_speed_um_s, -300000);
  EXPECT_EQ(p.psi2_raw, 16300u);
  EXPECT_EQ(a.counter, 7u);
  // The other key: wrong key id; the same key id with other bytes (forged id): bad MAC.
  EXPECT_EQ(decodeV2(b.data(), b.size(), testKey(1), c, a), DecodeStatus::kWrongKey);
  LinkKey forged = testKey(1);
  forged.id = testKey().id;
  EXPECT_EQ(decodeV2(b.data(), b.size(), forged, c, a), DecodeStatus::kBadMac);
}

TEST(ProtocolV2, EverySingleByteFlipIsRejected) {
  for (const char* hex : {kCmdVector, kMeasVector}) {
    const Bytes good = fromHex(hex);
    for (std::size_t i = 0; i < good.size(); ++i) {
      for (int bit = 0; bit < 8; ++bit) {
        Bytes b = good;
        b[i] ^= static_cast<std::uint8_t>(1u << bit);
        CommandPacket c;
        MeasurementPacket m;
        AuthFields a;
        EXPECT_NE(decodeV2(b.data(), b.size(), testKey(), c, a), DecodeStatus::kOk) << i;
        EXPECT_NE(decodeV2(b.data(), b.size(), testKey(), m, a), DecodeStatus::kOk) << i;
      }
      Bytes b = good;
      b[i] ^= 0xFF;
      CommandPacket c;
      MeasurementPacket m;
      AuthFields a;
      EXPECT_NE(decodeV2(b.data(), b.size(), testKey(), c, a), DecodeStatus::kOk) << i;
      EXPECT_NE(decodeV2(b.data(), b.size(), testKey(), m, a), DecodeStatus::kOk) << i;
    }
    // Truncated and extended.
    Bytes s = good;
    s.pop_back();
    CommandPacket c;
    AuthFields a;
    EXPECT_EQ(decodeV2(s.data(), s.size(), testKey(), c, a), DecodeStatus::kWrongSize);
  }
}

TEST(ProtocolV2, V1AtAV2EndpointAndV2AtAV1EndpointAreDropped) {
  Pair p;
  ASSERT_EQ(p.handshake(), 2);
  CommandPacket c;
  c.sequence = 99;
  std::uint8_t b[kCommandSize];
  encode(c, b);  // a valid v1 command (CRC)
  CommandPacket out;
  EXPECT_EQ(p.rig.receive(b, sizeof b, out), V::kRejected);
  EXPECT_EQ(p.rig.stats().unauthenticated, 1u);
  EXPECT_NE(p.rig.authError().find("v1"), std::string::npos);
  LinkEndpoint old(v1(), LinkEndpoint::Receives::kCommands);
  const Bytes v2cmd = p.command();
  EXPECT_EQ(old.receive(v2cmd.data(), v2cmd.size(), out), V::kRejected);
  EXPECT_EQ(old.receive(b, sizeof b, out), V::kAccepted);
  EXPECT_EQ(old.version(), 1);
  EXPECT_EQ(old.packetSize(), kMeasurementSize);
}

TEST(SecureLink, HandshakeOpensBothSessionsInOneRoundTrip) {
  Pair p;
  // The rig's first measurement echoes nothing: stale for the PC, which learns the challenge.
  EXPECT_EQ(p.toPc(p.measurement()), V::kNotNewest);
  EXPECT_EQ(p.pc.stats().stale_session, 1u);
  // The PC's command echoes it: the rig opens the PC's session.
  EXPECT_EQ(p.toRig(p.command()), V::kAccepted);
  EXPECT_EQ(p.toPc(p.measurement()), V::kAccepted);
  EXPECT_EQ(p.pc.stats().sessions, 1u);
  EXPECT_EQ(p.rig.stats().sessions, 1u);
  EXPECT_EQ(p.pc.peerSession(), p.rig.session());
  EXPECT_EQ(p.rig.peerSession(), p.pc.session());
}

TEST(SecureLink, OnlyNewerCountersAreAcceptedWindowClassifiesDrops) {
  Pair p;
  ASSERT_GT(p.handshake(), 0);
  std::vector<Bytes> m;
  for (int i = 0; i < 200; ++i) m.push_back(p.measurement(i));
  // Deliver 0..99 except 50, then 150: in order, then a gap.
  for (int i = 0; i < 100; ++i)
    if (i != 50) {
      EXPECT_EQ(p.toPc(m[i]), V::kAccepted) << i;
    }
  EXPECT_EQ(p.pc.sequence().lost(), 1u);
  // The late one (inside the window) is dropped, counted late, and no longer lost.
  EXPECT_EQ(p.toPc(m[50]), V::kNotNewest);
  EXPECT_EQ(p.pc.sequence().outOfOrder(), 1u);
  EXPECT_EQ(p.pc.sequence().lost(), 0u);
  // Duplicate of the newest and of one inside the window.
  EXPECT_EQ(p.toPc(m[99]), V::kNotNewest);
  EXPECT_EQ(p.toPc(m[40]), V::kNotNewest);
  EXPECT_EQ(p.pc.sequence().duplicates(), 2u);
  // Window edges: newest 99; 99 - 63 = 36 is inside (duplicate), 99 - 64 = 35 is outside (old).
  EXPECT_EQ(p.toPc(m[36]), V::kNotNewest);
  EXPECT_EQ(p.pc.sequence().duplicates(), 3u);
  EXPECT_EQ(p.toPc(m[35]), V::kNotNewest);
  EXPECT_EQ(p.pc.sequence().outOfOrder(), 2u);
  // Unlike v1, packets far behind never resync, however many in a row.
  for (int i = 0; i < 30; ++i) EXPECT_EQ(p.toPc(m[i]), V::kNotNewest);
  EXPECT_EQ(p.pc.sequence().resyncs(), 0u);
  // A jump to 150: accepted, 100..149 (50) counted lost; 120 (never seen, inside the window)
  // is late and un-lost; 150 - 64 = 86 is outside: old.
  EXPECT_EQ(p.toPc(m[150]), V::kAccepted);
  EXPECT_EQ(p.pc.sequence().lost(), 50u);
  EXPECT_EQ(p.toPc(m[120]), V::kNotNewest);
  EXPECT_EQ(p.pc.sequence().lost(), 49u);
  const std::uint64_t old = p.pc.sequence().outOfOrder();
  EXPECT_EQ(p.toPc(m[150 - 64]), V::kNotNewest);
  EXPECT_EQ(p.pc.sequence().outOfOrder(), old + 1);
  EXPECT_EQ(p.pc.sequence().duplicates(), 3u);
  EXPECT_EQ(p.pc.stats().sessions, 1u);
}

TEST(SecureLink, ReplayOfAnEarlierSessionCannotOpenASession) {
  Pair p;
  ASSERT_GT(p.handshake(), 0);
  std::vector<Bytes> session_a;
  for (int i = 0; i < 50; ++i) {
    session_a.push_back(p.measurement(1000 + i));
    EXPECT_EQ(p.toPc(session_a.back()), V::kAccepted);
    p.toRig(p.command());
  }
  // The rig restarts (session B): a new endpoint, same key.
  p.rig = LinkEndpoint(v2(), LinkEndpoint::Receives::kCommands);
  const int n = p.handshake();
  EXPECT_GT(n, 0);
  EXPECT_LE(n, 2);
  EXPECT_EQ(p.pc.stats().sessions, 2u);
  const std::uint64_t b = p.pc.peerSession();
  EXPECT_EQ(b, p.rig.session());
  // Replay all of session A: authentic, but stale.
  const std::uint64_t accepted = p.pc.stats().accepted;
  for (const Bytes& x : session_a) EXPECT_EQ(p.toPc(x), V::kNotNewest);
  EXPECT_EQ(p.pc.stats().accepted, accepted);
  EXPECT_EQ(p.pc.peerSession(), b);
  EXPECT_EQ(p.pc.stats().stale_session, 1u + session_a.size() + (n == 2 ? 1u : 0u));
  // The genuine link goes on.
  p.toRig(p.command());
  EXPECT_EQ(p.toPc(p.measurement()), V::kAccepted);
  // Replays of session B's own early packets: old counters.
  const Bytes early = p.measurement();
  EXPECT_EQ(p.toPc(early), V::kAccepted);
  EXPECT_EQ(p.toPc(early), V::kNotNewest);
}

TEST(SecureLink, ReplayOfTheFirstSessionAfterARestartOfTheReceiver) {
  // The PC restarts: its new endpoint has never seen any session, and a captured measurement
  // of the running rig echoes the old PC's challenge, not the new one.
  Pair p;
  ASSERT_GT(p.handshake(), 0);
  const Bytes captured = p.measurement();
  p.pc = LinkEndpoint(v2(), LinkEndpoint::Receives::kMeasurements);
  EXPECT_EQ(p.toPc(captured), V::kNotNewest);
  EXPECT_FALSE(p.pc.hasPeerSession());
  EXPECT_GT(p.handshake(), 0);  // and the genuine rig is back at once
}

TEST(SecureLink, BothSidesRestartingRecover) {
  Pair p;
  ASSERT_GT(p.handshake(), 0);
  p.pc = LinkEndpoint(v2(), LinkEndpoint::Receives::kMeasurements);
  p.rig = LinkEndpoint(v2(), LinkEndpoint::Receives::kCommands);
  EXPECT_GT(p.handshake(), 0);
}

TEST(SecureLink, WrongKeyIsReportedWithBothKeyIds) {
  LinkEndpoint pc(v2(), LinkEndpoint::Receives::kMeasurements);
  LinkEndpoint rig(v2(9), LinkEndpoint::Receives::kCommands);
  MeasurementPacket m;
  std::uint8_t b[kMaxPacketSize];
  const std::size_t n = rig.seal(m, b);
  EXPECT_EQ(pc.receive(b, n, m), V::kRejected);
  EXPECT_EQ(pc.stats().wrong_key, 1u);
  EXPECT_EQ(pc.authError(), "authentication failed (key id " + toHex(testKey().id) + " vs " +
                                toHex(testKey(9).id) + ")");
}

TEST(SecureLink, SealedCountersAndSessionsAreFresh) {
  LinkEndpoint a(v2(), LinkEndpoint::Receives::kMeasurements);
  LinkEndpoint b(v2(), LinkEndpoint::Receives::kMeasurements);
  EXPECT_NE(a.session(), b.session());
  EXPECT_NE(a.session(), 0u);
  CommandPacket c;
  std::uint8_t x[kMaxPacketSize];
  for (std::uint32_t i = 1; i <= 3; ++i) {
    EXPECT_EQ(a.seal(c, x), kCommandSizeV2);
    EXPECT_EQ(c.sequence, i);
  }
}
