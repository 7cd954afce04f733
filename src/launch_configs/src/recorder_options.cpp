#include "launch_configs/recorder_options.h"

#include <algorithm>
#include <cctype>
#include <stdexcept>

namespace launch_configs {

const char* const kRecorderUsage =
    "usage: recorder (-O NAME[.bag] | -o PREFIX) TOPIC [TOPIC ...]\n"
    "  Records every message of the topics, none dropped, into one bag; on SIGINT it writes\n"
    "  what has arrived and closes the bag (NAME.bag.active until then).";

bool validTopicName(const std::string& name) {
  if (name.empty()) return false;
  std::size_t i = 0;
  if (name[0] == '/' || name[0] == '~') i = 1;
  if (name[0] == '~' && name.size() > 1 && name[1] == '/') i = 2;
  if (i >= name.size()) return false;
  bool segment_start = true;
  for (; i < name.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(name[i]);
    if (c == '/') {
      if (segment_start) return false;  // empty segment ("//" or a trailing "/")
      segment_start = true;
      continue;
    }
    if (segment_start && !(std::isalpha(c) || c == '_')) return false;
    if (!(std::isalnum(c) || c == '_')) return false;
    segment_start = false;
  }
  return !segment_start;
}

namespace {

std::string stamped(const std::string& prefix, std::time_t now) {
  std::tm tm{};
  localtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d-%H-%M-%S", &tm);
  return prefix + "_" + buf + ".bag";
}

bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

RecorderOptions parseRecorderArgs(const std::vector<std::string>& args, std::time_t now) {
  RecorderOptions o;
  std::string name_flag;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "-O" || a == "-o") {
      if (!name_flag.empty()) {
        throw std::invalid_argument("give one of -O NAME and -o PREFIX, once (got " + name_flag +
                                    " and " + a + ")");
      }
      if (i + 1 >= args.size() || args[i + 1].empty() || args[i + 1][0] == '-') {
        throw std::invalid_argument(a + " needs a " + (a == "-O" ? "bag name" : "prefix"));
      }
      name_flag = a;
      const std::string v = args[++i];
      o.bag = a == "-O" ? (endsWith(v, ".bag") ? v : v + ".bag") : stamped(v, now);
    } else if (!a.empty() && a[0] == '-') {
      throw std::invalid_argument("unknown option '" + a + "' (allowed: -O NAME, -o PREFIX)");
    } else if (!validTopicName(a)) {
      throw std::invalid_argument("'" + a +
                                  "' is not a topic name (letters, digits, '_' and '/', each "
                                  "name starting with a letter)");
    } else if (std::find(o.topics.begin(), o.topics.end(), a) == o.topics.end()) {
      o.topics.push_back(a);
    }
  }
  if (name_flag.empty()) throw std::invalid_argument("no bag given: -O NAME or -o PREFIX");
  if (o.topics.empty()) throw std::invalid_argument("no topic given: name at least one");
  return o;
}

}  // namespace launch_configs
