// rig_keygen: makes a rig link key file (protocol v2): 32 random bytes from libsodium, mode 0600.
// Prints the key id (first 4 bytes of SHA-256 of the key, hex) on stdout, never the key.
#include <sys/stat.h>

#include <cstdio>
#include <cstring>
#include <string>

#include "rig_rt/link_key.h"

namespace {
const char* kUsage =
    "usage: rig_keygen --out FILE [--force]\n"
    "\n"
    "Writes a new key for the authenticated rig link (protocol v2): 32 random bytes from\n"
    "libsodium, file mode 0600, and prints its key id (8 hex digits: the first 4 bytes of\n"
    "SHA-256 of the key), never the key. Give the same file to both sides: rig_rt's config key\n"
    "key_file and rig_driver's parameter ~key_file. Copy it only over a private channel (scp)\n"
    "and keep it 0600; a key checked into git comes back 0644 and is refused.\n"
    "\n"
    "  --out FILE   the key file to write (refused if it exists, unless --force)\n"
    "  --force      replace an existing file (key rotation: restart both sides after it)\n"
    "  -h, --help   this help\n"
    "\n"
    "Exit status: 0 written, 1 cannot write, 2 bad arguments.\n";
}  // namespace

int main(int argc, char** argv) {
  std::string out;
  bool force = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (a == "--out" && i + 1 < argc) {
      out = argv[++i];
    } else if (a == "--force") {
      force = true;
    } else {
      std::fprintf(stderr,
                   "rig_keygen: unknown or incomplete argument '%s' (allowed: --out FILE, "
                   "--force, --help)\n",
                   a.c_str());
      return 2;
    }
  }
  if (out.empty()) {
    std::fprintf(stderr, "rig_keygen: --out FILE is required\n%s", kUsage);
    return 2;
  }
  struct stat st {};
  if (!force && ::lstat(out.c_str(), &st) == 0) {
    std::fprintf(stderr, "rig_keygen: '%s' exists: not replaced (--force replaces it)\n",
                 out.c_str());
    return 2;
  }
  try {
    const rig_rt::LinkKey k = rig_rt::generateKeyFile(out);
    std::printf("%s\n", rig_rt::toHex(k.id).c_str());
    std::fprintf(stderr, "rig_keygen: wrote %s (mode 0600), key id %s\n", out.c_str(),
                 rig_rt::toHex(k.id).c_str());
  } catch (const rig_rt::KeyError& e) {
    std::fprintf(stderr, "rig_keygen: %s\n", e.what());
    return 1;
  }
  return 0;
}
