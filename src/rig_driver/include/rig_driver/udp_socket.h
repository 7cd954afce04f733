// Minimal IPv4 UDP socket for the rig link (POSIX, no ROS). One bound socket, one fixed peer:
// receive() reports whether a datagram came from that peer, so that everything else can be
// dropped and counted.
#pragma once

#include <netinet/in.h>

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace rig_driver {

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
  };
  // Waits up to timeout_ms (0: no wait) for one datagram. size 0 when none arrived.
  Datagram receive(std::uint8_t* buf, std::size_t cap, int timeout_ms);
  // Sends to the peer; returns false on failure (errno kept).
  bool send(const std::uint8_t* data, std::size_t n);

  int fd() const { return fd_; }
  sockaddr_in localAddress() const;
  const sockaddr_in& peer() const { return peer_; }
  void setPeer(const sockaddr_in& peer) { peer_ = peer; }

 private:
  int fd_ = -1;
  sockaddr_in peer_{};
};

}  // namespace rig_driver
