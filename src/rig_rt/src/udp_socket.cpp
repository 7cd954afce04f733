#include "rig_rt/udp_socket.h"

#include <arpa/inet.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace rig_rt {

sockaddr_in makeAddress(const std::string& host, int port, const std::string& what) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  if (port < 0 || port > 65535)
    throw UdpError("parameter '" + what + "_port' = " + std::to_string(port) +
                   ": allowed [0, 65535]");
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  if (inet_pton(AF_INET, host.c_str(), &a.sin_addr) != 1)
    throw UdpError("parameter '" + what + "_host' = '" + host +
                   "': not a dotted IPv4 address (e.g. 127.0.0.1)");
  return a;
}

bool isLoopback(const sockaddr_in& a) { return (ntohl(a.sin_addr.s_addr) >> 24) == 127; }

std::string toString(const sockaddr_in& a) {
  char b[INET_ADDRSTRLEN] = {};
  inet_ntop(AF_INET, &a.sin_addr, b, sizeof b);
  return std::string(b) + ":" + std::to_string(ntohs(a.sin_port));
}

UdpSocket::UdpSocket(const sockaddr_in& local, const sockaddr_in& peer) : peer_(peer) {
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw UdpError(std::string("socket(): ") + std::strerror(errno));
  // Room for bursts on a busy machine (the kernel caps it at net.core.rmem_max).
  const int rcvbuf = 1 << 20;
  ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&local), sizeof local) != 0) {
    const std::string e = std::strerror(errno);
    ::close(fd_);
    throw UdpError("cannot bind " + toString(local) + ": " + e);
  }
}

UdpSocket::~UdpSocket() {
  if (fd_ >= 0) ::close(fd_);
}

sockaddr_in UdpSocket::localAddress() const {
  sockaddr_in a{};
  socklen_t len = sizeof a;
  ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
  return a;
}

UdpSocket::Datagram UdpSocket::receive(std::uint8_t* buf, std::size_t cap, int timeout_ms) {
  Datagram d;
  if (timeout_ms > 0) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, timeout_ms) <= 0) return d;
  }
  sockaddr_in from{};
  iovec iov{buf, cap};
  alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timespec))];
  msghdr m{};
  m.msg_name = &from;
  m.msg_namelen = sizeof from;
  m.msg_iov = &iov;
  m.msg_iovlen = 1;
  m.msg_control = control;
  m.msg_controllen = sizeof control;
  const ssize_t n = ::recvmsg(fd_, &m, MSG_DONTWAIT | MSG_TRUNC);
  if (n <= 0) return d;
  // A datagram longer than the buffer is reported with its true length (MSG_TRUNC) so that the
  // decoder rejects it as the wrong size.
  d.size = static_cast<std::size_t>(n);
  d.from = from;
  d.from_peer = m.msg_namelen == sizeof from && from.sin_family == AF_INET &&
                from.sin_addr.s_addr == peer_.sin_addr.s_addr && from.sin_port == peer_.sin_port;
  for (cmsghdr* c = CMSG_FIRSTHDR(&m); c != nullptr; c = CMSG_NXTHDR(&m, c)) {
    if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMPNS) {
      timespec ts;
      std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
      d.rx_ns = static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
    }
  }
  return d;
}

bool UdpSocket::enableTimestamps() {
  const int on = 1;
  return ::setsockopt(fd_, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on) == 0;
}

bool UdpSocket::send(const std::uint8_t* data, std::size_t n) {
  return ::sendto(fd_, data, n, MSG_DONTWAIT, reinterpret_cast<const sockaddr*>(&peer_),
                  sizeof peer_) == static_cast<ssize_t>(n);
}

}  // namespace rig_rt
