// rig_keygen: makes a rig link key file (protocol v2): 32 random bytes from libsodium, mode 0600.
// Prints the key id (first 4 bytes of SHA-256 of the key, hex) on stdout, never the key.
#include <sys/stat.h>

#include <cstdio>
#include <cstring>
#include <iostream>
#include <string>

#include "rig_rt/link_key.h"
#include "sim_core/cli.h"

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

int generate(const sim_core::cli::Args& a) {
  const std::string out = a.get("out");
  if (out.empty()) throw sim_core::cli::UsageError("flag --out: empty path");
  struct stat st {};
  if (!a.flag("force") && ::lstat(out.c_str(), &st) == 0) {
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

}  // namespace

int main(int argc, char** argv) {
  sim_core::cli::Command c;
  c.usage = kUsage;
  c.values = {"out"};
  c.switches = {"force"};
  c.required = {"out"};
  c.run = [](const sim_core::cli::Args& a, std::ostream&, std::ostream&) { return generate(a); };
  return sim_core::cli::runCommand("rig_keygen", c, argc, argv, std::cout, std::cerr);
}
