// Minimal IPv4 UDP socket for the rig link (POSIX, no ROS), used by the driver and by rig_rt.
// One bound socket (port 0: the OS chooses one, localAddress() tells which), one peer:
// receive() reports whether a datagram came from that peer, so that everything else can be
// dropped and counted, and its source address and (with enableTimestamps) the kernel's receive
// time. receive(..., 0) never blocks.
#pragma once

#include <netinet/in.h>

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace rig_rt {

class UdpError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Parses a dotted IPv4 address and port; throws UdpError naming `what` when invalid.
sockaddr_in makeAddress(const std::string& host, int port, const std::string& what);
bool isLoopback(const sockaddr_in& a);
std::string toString(const sockaddr_in& a);

class UdpSocket {
 public:
  // Binds to local (port 0 = any free port) and remembers peer. Throws UdpError.
  UdpSocket(const sockaddr_in& local, const sockaddr_in& peer);
  ~UdpSocket();
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;

  struct Datagram {
    std::size_t size = 0;
    bool from_peer = false;
    sockaddr_in from{};
    std::int64_t rx_ns = -1;  // kernel receive time (CLOCK_REALTIME) [ns]; -1 without
  };
  // Waits up to timeout_ms (0: no wait) for one datagram. size 0 when none arrived.
  Datagram receive(std::uint8_t* buf, std::size_t cap, int timeout_ms);
  // Sends to the peer; returns false on failure (errno kept).
  bool send(const std::uint8_t* data, std::size_t n);

  // Asks the kernel for receive time stamps (SO_TIMESTAMPNS). Returns false when refused.
  bool enableTimestamps();

  int fd() const { return fd_; }
  sockaddr_in localAddress() const;
  const sockaddr_in& peer() const { return peer_; }
  void setPeer(const sockaddr_in& peer) { peer_ = peer; }

 private:
  int fd_ = -1;
  sockaddr_in peer_{};
};

}  // namespace rig_rt
