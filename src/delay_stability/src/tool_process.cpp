#include "delay_stability/tool_process.h"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

extern char** environ;

namespace delay_stability {

namespace {

std::vector<std::string> pathList(const char* var) {
  std::vector<std::string> out;
  if (const char* v = std::getenv(var)) {
    std::istringstream s(v);
    std::string dir;
    while (std::getline(s, dir, ':'))
      if (!dir.empty()) out.push_back(dir);
  }
  return out;
}

std::string firstReadable(const std::vector<std::string>& tried, const std::string& what) {
  for (const std::string& f : tried)
    if (access(f.c_str(), R_OK) == 0) return f;
  std::string msg = "cannot find " + what + " (looked in:";
  for (const std::string& f : tried) msg += " " + f;
  throw std::runtime_error(msg + ")");
}

}  // namespace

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
  for (const std::string& d : pathList("CMAKE_PREFIX_PATH"))
    tried.push_back(d + "/lib/" + pkg + "/" + name);
  std::string what = pkg + "'s script " + name;
  if (env_override) what += std::string(" (or set ") + env_override + " to its path)";
  return firstReadable(tried, what);
}

std::string findPackageFile(const std::string& pkg, const std::string& relpath) {
  std::vector<std::string> tried;
  for (const std::string& d : pathList("ROS_PACKAGE_PATH")) {
    tried.push_back(d + "/" + pkg + "/" + relpath);
    if (d == pkg || (d.size() > pkg.size() &&
                     d.compare(d.size() - pkg.size() - 1, pkg.size() + 1, "/" + pkg) == 0))
      tried.push_back(d + "/" + relpath);  // the entry is the package directory itself
  }
  for (const std::string& d : pathList("CMAKE_PREFIX_PATH"))
    tried.push_back(d + "/share/" + pkg + "/" + relpath);
  return firstReadable(tried, pkg + "'s " + relpath);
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

}  // namespace delay_stability
