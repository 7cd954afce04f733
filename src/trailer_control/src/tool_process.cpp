#include "trailer_control/tool_process.h"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

extern char** environ;

namespace trailer_control {

std::string selfPath() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return "";
  buf[n] = 0;
  return buf;
}

std::string dirName(const std::string& p) {
  const auto s = p.rfind('/');
  return s == std::string::npos ? "." : s == 0 ? "/" : p.substr(0, s);
}

std::string findToolScript(const std::string& pkg, const std::string& name,
                           const char* env_override) {
  if (env_override) {
    const char* env = std::getenv(env_override);
    if (env && *env) return env;
  }
  std::vector<std::string> tried;
  const std::string self = selfPath();
  if (!self.empty()) tried.push_back(dirName(dirName(self)) + "/" + pkg + "/" + name);
  if (const char* cpp = std::getenv("CMAKE_PREFIX_PATH")) {
    std::istringstream s(cpp);
    std::string dir;
    while (std::getline(s, dir, ':'))
      if (!dir.empty()) tried.push_back(dir + "/lib/" + pkg + "/" + name);
  }
  for (const std::string& f : tried)
    if (access(f.c_str(), R_OK) == 0) return f;
  std::string msg = "cannot find " + pkg + "'s script " + name + " (looked in:";
  for (const std::string& f : tried) msg += " " + f;
  if (env_override) msg += std::string("; set ") + env_override + " to its path";
  throw std::runtime_error(msg + ")");
}

int runProcess(const std::vector<std::string>& argv, std::string* captured) {
  if (argv.empty()) return -1;
  int pipefd[2] = {-1, -1};
  if (pipe(pipefd) != 0) return -1;
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  if (captured)
    posix_spawn_file_actions_adddup2(&fa, pipefd[1], 1);
  else
    posix_spawn_file_actions_adddup2(&fa, 2, 1);
  posix_spawn_file_actions_addclose(&fa, pipefd[0]);
  posix_spawn_file_actions_addclose(&fa, pipefd[1]);
  std::vector<char*> cargv;
  for (const auto& s : argv) cargv.push_back(const_cast<char*>(s.c_str()));
  cargv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, cargv[0], &fa, nullptr, cargv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  close(pipefd[1]);
  if (rc != 0) {
    close(pipefd[0]);
    return -1;
  }
  char buf[4096];
  ssize_t n;
  while ((n = read(pipefd[0], buf, sizeof buf)) > 0 || (n < 0 && errno == EINTR))
    if (n > 0 && captured) captured->append(buf, static_cast<std::size_t>(n));
  close(pipefd[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

int runPython(const std::string& script, const std::vector<std::string>& args) {
  std::vector<std::string> argv = {"/usr/bin/python3", script};
  argv.insert(argv.end(), args.begin(), args.end());
  return runProcess(argv, nullptr);
}

}  // namespace trailer_control
