// The simulated rig's local control socket (AF_UNIX datagrams, file mode 0600; only the sim HAL
// opens one, a real rig has none). The ROS node rig_driver/rig_emulator forwards its services
// over it. Text, one message per datagram:
//   client -> rig                          rig -> client
//   hello                                  ok hello V <m/s> jackknife_limit <rad> steering_limit
//   <rad> reset X Y psi1 psi2 sigma1 sigma2 sigma3 delta   ok reset | error <why> link_drop 0|1 ok
//   link_drop estop_button 0|1                       ok estop_button servo_fault 0|1 ok servo_fault
//   faults <7 measurement> <7 command>     ok faults | error <why>
//       each 7 = loss duplicate reorder corrupt extra_delay jitter link_drop
// and after a hello, every measurement period, to the client that said it:
//   truth <model t> X Y psi1 psi2 sigma1 sigma2 sigma3 <delta> <servo target> <armed 0|1>
//         <jackknifed 0|1> <status bits>
// Non-blocking on the rig side (the loop never waits on it). POSIX only.
#pragma once

#include <sys/socket.h>
#include <sys/un.h>

#include <string>
#include <vector>

#include "rig_rt/fault_injector.h"

namespace rig_rt {

// Splits a message into words.
std::vector<std::string> splitWords(const std::string& s);
// The 14 numbers of a `faults` message; false (why set) when malformed or out of range.
bool parseFaults(const std::vector<std::string>& words, FaultConfig& measurement,
                 FaultConfig& command, std::string* why);
std::string formatFaults(const FaultConfig& measurement, const FaultConfig& command);

class SimControlServer {
 public:
  // Binds path (an old socket file there is replaced). Throws std::runtime_error.
  explicit SimControlServer(const std::string& path);
  ~SimControlServer();
  SimControlServer(const SimControlServer&) = delete;
  SimControlServer& operator=(const SimControlServer&) = delete;

  // The next message, or false when none is waiting. Remembers its sender for reply().
  bool receive(std::string& msg);
  void reply(const std::string& msg);
  // Telemetry to the last client that said hello (dropped when it is gone or busy).
  void telemetry(const std::string& msg);
  void setTelemetryToLastSender() {
    tel_ = last_;
    tel_len_ = last_len_;
  }

 private:
  int fd_ = -1;
  std::string path_;
  sockaddr_un last_{}, tel_{};
  socklen_t last_len_ = 0, tel_len_ = 0;
};

class SimControlClient {
 public:
  // Autobinds an abstract address so that the rig can answer. Throws std::runtime_error.
  explicit SimControlClient(const std::string& server_path);
  ~SimControlClient();
  SimControlClient(const SimControlClient&) = delete;
  SimControlClient& operator=(const SimControlClient&) = delete;

  bool send(const std::string& msg);
  // Waits up to timeout_ms for a message; false when none came.
  bool receive(std::string& msg, int timeout_ms);

 private:
  int fd_ = -1;
  sockaddr_un server_{};
  socklen_t server_len_ = 0;
};

}  // namespace rig_rt
