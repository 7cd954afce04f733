#include "rig_rt/secure_link.h"

namespace rig_rt {

LinkConfig linkConfigFrom(const std::string& key_file, bool allow_unauthenticated) {
  LinkConfig c;
  if (!key_file.empty() && allow_unauthenticated)
    throw KeyError(
        "both 'key_file' and 'allow_unauthenticated: true' given: a key means protocol v2, "
        "which drops every v1 packet; give one of them");
  c.allow_unauthenticated = allow_unauthenticated;
  if (!key_file.empty()) c.key = loadKeyFile(key_file);
  validate(c);
  return c;
}

void validate(const LinkConfig& c) {
  if (!c.key && !c.allow_unauthenticated)
    throw KeyError(
        "no 'key_file': the rig link is authenticated (protocol v2) and needs the key file "
        "(rig_keygen --out FILE makes one); 'allow_unauthenticated: true' runs the "
        "unauthenticated protocol v1 instead");
}

void LinkStats::count(DecodeStatus s) {
  switch (s) {
    case DecodeStatus::kOk:
      break;
    case DecodeStatus::kWrongSize:
      ++wrong_size;
      break;
    case DecodeStatus::kWrongMagic:
      ++wrong_magic;
      break;
    case DecodeStatus::kWrongVersion:
      ++wrong_version;
      break;
    case DecodeStatus::kBadCrc:
      ++bad_crc;
      break;
    case DecodeStatus::kUnauthenticated:
      ++unauthenticated;
      break;
    case DecodeStatus::kWrongKey:
      ++wrong_key;
      break;
    case DecodeStatus::kBadMac:
      ++bad_mac;
      break;
  }
}

LinkEndpoint::LinkEndpoint(const LinkConfig& c, Receives rx)
    : key_(c.key),
      rx_(rx),
      seq_(c.key ? 0 : 3,
           c.key ? SequenceTracker::Mode::kMonotonic64 : SequenceTracker::Mode::kWrapping32) {
  validate(c);
  if (key_) {
    session_ = randomNonZero64();
    challenge_ = randomNonZero64();
  }
}

std::size_t LinkEndpoint::packetSize() const {
  const bool meas_out = rx_ == Receives::kCommands;
  if (key_) return meas_out ? kMeasurementSizeV2 : kCommandSizeV2;
  return meas_out ? kMeasurementSize : kCommandSize;
}

std::string LinkEndpoint::authError() const {
  if (stats_.wrong_key > 0)
    return "authentication failed (key id " + keyId() + " vs " + toHex(stats_.last_wrong_key) + ")";
  if (stats_.bad_mac > 0) return "authentication failed (bad MAC)";
  if (key_ && stats_.unauthenticated > 0)
    return "authentication failed (the peer sends unauthenticated protocol v1)";
  return "";
}

template <class P>
LinkEndpoint::Verdict LinkEndpoint::receiveImpl(const std::uint8_t* d, std::size_t n, P& out) {
  P p;
  if (!key_) {  // v1
    const DecodeStatus s = decode(d, n, p);
    if (s != DecodeStatus::kOk) {
      // A v2 packet here is as unauthenticated as any other stranger's: counted as wrong size.
      stats_.count(s);
      return Verdict::kRejected;
    }
    const std::uint64_t resyncs = seq_.resyncs();
    if (!SequenceTracker::isNewest(seq_.update(p.sequence))) {
      ++stats_.not_newest;
      return Verdict::kNotNewest;
    }
    if (seq_.resyncs() != resyncs || !have_peer_) ++stats_.sessions;
    have_peer_ = true;
    ++stats_.accepted;
    out = p;
    return Verdict::kAccepted;
  }
  AuthFields a;
  const DecodeStatus s = decodeV2(d, n, *key_, p, a);
  if (s != DecodeStatus::kOk) {
    stats_.count(s);
    if (s == DecodeStatus::kWrongKey && d != nullptr)
      for (std::size_t i = 0; i < kKeyIdBytes; ++i) stats_.last_wrong_key[i] = d[8 + i];
    return Verdict::kRejected;
  }
  if (!have_peer_ || a.session != peer_session_) {
    // A session we have not accepted: it opens only by echoing our current challenge.
    if (a.echo != challenge_) {
      ++stats_.stale_session;
      echo_ = a.challenge;  // let the peer prove itself with our next packet
      return Verdict::kNotNewest;
    }
    have_peer_ = true;
    peer_session_ = a.session;
    seq_.reset();
    seq_.update(a.counter);
    challenge_ = randomNonZero64();  // nothing sent before now can echo the new one
    ++stats_.sessions;
  } else if (!SequenceTracker::isNewest(seq_.update(a.counter))) {
    ++stats_.not_newest;
    return Verdict::kNotNewest;
  }
  echo_ = a.challenge;
  ++stats_.accepted;
  out = p;
  return Verdict::kAccepted;
}

LinkEndpoint::Verdict LinkEndpoint::receive(const std::uint8_t* d, std::size_t n,
                                            MeasurementPacket& out) {
  if (rx_ != Receives::kMeasurements) {
    stats_.count(DecodeStatus::kWrongMagic);
    return Verdict::kRejected;
  }
  return receiveImpl(d, n, out);
}

LinkEndpoint::Verdict LinkEndpoint::receive(const std::uint8_t* d, std::size_t n,
                                            CommandPacket& out) {
  if (rx_ != Receives::kCommands) {
    stats_.count(DecodeStatus::kWrongMagic);
    return Verdict::kRejected;
  }
  return receiveImpl(d, n, out);
}

DecodeStatus LinkEndpoint::check(const std::uint8_t* d, std::size_t n) const {
  AuthFields a;
  if (rx_ == Receives::kMeasurements) {
    MeasurementPacket p;
    return key_ ? decodeV2(d, n, *key_, p, a) : decode(d, n, p);
  }
  CommandPacket p;
  return key_ ? decodeV2(d, n, *key_, p, a) : decode(d, n, p);
}

template <class P>
std::size_t LinkEndpoint::sealImpl(P& p, std::uint8_t* out) {
  ++counter_;
  p.sequence = static_cast<std::uint32_t>(counter_);
  if (!key_) {
    encode(p, out);
    return packetSize();
  }
  AuthFields a;
  a.key_id = key_->id;
  a.session = session_;
  a.counter = counter_;
  a.challenge = challenge_;
  a.echo = echo_;
  encodeV2(p, a, *key_, out);
  return packetSize();
}

std::size_t LinkEndpoint::seal(MeasurementPacket& p, std::uint8_t* out) {
  if (rx_ != Receives::kCommands) return 0;
  return sealImpl(p, out);
}

std::size_t LinkEndpoint::seal(CommandPacket& p, std::uint8_t* out) {
  if (rx_ != Receives::kMeasurements) return 0;
  return sealImpl(p, out);
}

}  // namespace rig_rt
