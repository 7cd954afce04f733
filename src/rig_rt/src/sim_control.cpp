#include "rig_rt/sim_control.h"

#include <poll.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <stdexcept>

namespace rig_rt {

namespace {
sockaddr_un pathAddress(const std::string& path, socklen_t* len) {
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  if (path.empty() || path.size() >= sizeof a.sun_path)
    throw std::runtime_error("control socket path '" + path + "': empty or longer than " +
                             std::to_string(sizeof a.sun_path - 1) + " characters");
  std::memcpy(a.sun_path, path.c_str(), path.size());
  *len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + path.size() + 1);
  return a;
}

bool parseNumber(const std::string& s, double& v) {
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end != s.c_str() && *end == '\0' && std::isfinite(v);
}
}  // namespace

std::vector<std::string> splitWords(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> w;
  for (std::string x; in >> x;) w.push_back(x);
  return w;
}

bool parseFaults(const std::vector<std::string>& w, FaultConfig& m, FaultConfig& c,
                 std::string* why) {
  if (w.size() != 15) {
    if (why) *why = "faults needs 14 numbers";
    return false;
  }
  double v[14];
  for (int i = 0; i < 14; ++i) {
    if (!parseNumber(w[1 + i], v[i])) {
      if (why) *why = "faults: '" + w[1 + i] + "' is not a finite number";
      return false;
    }
  }
  FaultConfig a, b;
  FaultConfig* t[2] = {&a, &b};
  for (int k = 0; k < 2; ++k) {
    const double* x = v + 7 * k;
    t[k]->loss = x[0];
    t[k]->duplicate = x[1];
    t[k]->reorder = x[2];
    t[k]->corrupt = x[3];
    t[k]->extra_delay = x[4];
    t[k]->jitter = x[5];
    t[k]->link_drop = x[6] != 0.0;
  }
  try {
    validate(a);
    validate(b);
  } catch (const std::exception& e) {
    if (why) *why = e.what();
    return false;
  }
  m = a;
  c = b;
  return true;
}

std::string formatFaults(const FaultConfig& m, const FaultConfig& c) {
  std::ostringstream o;
  o.precision(17);
  o << "faults";
  for (const FaultConfig* f : {&m, &c})
    o << ' ' << f->loss << ' ' << f->duplicate << ' ' << f->reorder << ' ' << f->corrupt << ' '
      << f->extra_delay << ' ' << f->jitter << ' ' << (f->link_drop ? 1 : 0);
  return o.str();
}

SimControlServer::SimControlServer(const std::string& path) : path_(path) {
  socklen_t len = 0;
  const sockaddr_un a = pathAddress(path, &len);
  fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw std::runtime_error(std::string("control socket: ") + std::strerror(errno));
  ::unlink(path.c_str());
  const mode_t old = ::umask(0077);  // only this user may send to it
  const int rc = ::bind(fd_, reinterpret_cast<const sockaddr*>(&a), len);
  ::umask(old);
  if (rc != 0) {
    const std::string e = std::strerror(errno);
    ::close(fd_);
    throw std::runtime_error("cannot bind control socket '" + path + "': " + e);
  }
}

SimControlServer::~SimControlServer() {
  if (fd_ >= 0) ::close(fd_);
  ::unlink(path_.c_str());
}

bool SimControlServer::receive(std::string& msg) {
  char buf[512];
  last_len_ = sizeof last_;
  const ssize_t n = ::recvfrom(fd_, buf, sizeof buf - 1, MSG_DONTWAIT,
                               reinterpret_cast<sockaddr*>(&last_), &last_len_);
  if (n < 0) return false;
  msg.assign(buf, static_cast<std::size_t>(n));
  return true;
}

void SimControlServer::reply(const std::string& msg) {
  if (last_len_ > sizeof(sa_family_t))
    ::sendto(fd_, msg.data(), msg.size(), MSG_DONTWAIT, reinterpret_cast<const sockaddr*>(&last_),
             last_len_);
}

void SimControlServer::telemetry(const std::string& msg) {
  if (tel_len_ > sizeof(sa_family_t))
    ::sendto(fd_, msg.data(), msg.size(), MSG_DONTWAIT, reinterpret_cast<const sockaddr*>(&tel_),
             tel_len_);
}

SimControlClient::SimControlClient(const std::string& server_path) {
  server_ = pathAddress(server_path, &server_len_);
  fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw std::runtime_error(std::string("control socket: ") + std::strerror(errno));
  sockaddr_un self{};
  self.sun_family = AF_UNIX;
  // Address length of the family alone: Linux autobinds a unique abstract address.
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&self), sizeof(sa_family_t)) != 0) {
    const std::string e = std::strerror(errno);
    ::close(fd_);
    throw std::runtime_error("control socket autobind: " + e);
  }
}

SimControlClient::~SimControlClient() {
  if (fd_ >= 0) ::close(fd_);
}

bool SimControlClient::send(const std::string& msg) {
  return ::sendto(fd_, msg.data(), msg.size(), MSG_DONTWAIT,
                  reinterpret_cast<const sockaddr*>(&server_),
                  server_len_) == static_cast<ssize_t>(msg.size());
}

bool SimControlClient::receive(std::string& msg, int timeout_ms) {
  pollfd p{fd_, POLLIN, 0};
  if (::poll(&p, 1, timeout_ms) <= 0) return false;
  char buf[1024];
  const ssize_t n = ::recv(fd_, buf, sizeof buf, MSG_DONTWAIT);
  if (n < 0) return false;
  msg.assign(buf, static_cast<std::size_t>(n));
  return true;
}

}  // namespace rig_rt
