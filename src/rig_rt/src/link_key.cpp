#include "rig_rt/link_key.h"

#include <fcntl.h>
#include <sodium.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace rig_rt {

void initCrypto() {
  static const int rc = sodium_init();  // thread-safe once; 1 = already initialised
  if (rc < 0) throw KeyError("libsodium cannot be initialised (sodium_init failed)");
}

LinkKey makeKey(const std::uint8_t* bytes) {
  initCrypto();
  LinkKey k;
  std::memcpy(k.bytes.data(), bytes, kKeyBytes);
  std::uint8_t h[crypto_hash_sha256_BYTES];
  crypto_hash_sha256(h, k.bytes.data(), kKeyBytes);
  std::memcpy(k.id.data(), h, kKeyIdBytes);
  static_assert(sizeof(crypto_auth_hmacsha256_state) == kHmacStateBytes, "libsodium's state");
  crypto_auth_hmacsha256_state st;
  crypto_auth_hmacsha256_init(&st, k.bytes.data(), kKeyBytes);
  std::memcpy(k.hmac.data(), &st, sizeof st);
  sodium_memzero(&st, sizeof st);
  return k;
}

std::string toHex(const KeyId& id) {
  char b[2 * kKeyIdBytes + 1];
  for (std::size_t i = 0; i < kKeyIdBytes; ++i) std::snprintf(b + 2 * i, 3, "%02x", id[i]);
  return b;
}

namespace {
std::string sysError(const std::string& what, const std::string& path) {
  return what + " '" + path + "': " + std::strerror(errno);
}
}  // namespace

LinkKey loadKeyFile(const std::string& path) {
  if (path.empty()) throw KeyError("no key file given (an empty path)");
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK);
  if (fd < 0) throw KeyError(sysError("cannot open the key file", path));
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const std::string e = sysError("cannot stat the key file", path);
    ::close(fd);
    throw KeyError(e);
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    throw KeyError("the key file '" + path + "' is not a regular file");
  }
  if ((st.st_mode & 077) != 0) {
    ::close(fd);
    char m[8];
    std::snprintf(m, sizeof m, "%04o", static_cast<unsigned>(st.st_mode & 07777));
    throw KeyError("the key file '" + path + "' has mode " + m +
                   ": group and others must have no access (chmod 600 '" + path +
                   "'; a key checked out of git is 0644 and refused)");
  }
  if (st.st_size != static_cast<off_t>(kKeyBytes)) {
    ::close(fd);
    throw KeyError("the key file '" + path + "' holds " + std::to_string(st.st_size) +
                   " bytes: a key is exactly 32 bytes (make one with rig_keygen --out FILE)");
  }
  std::uint8_t b[kKeyBytes + 1];
  std::size_t got = 0;
  while (got < sizeof b) {
    const ssize_t r = ::read(fd, b + got, sizeof b - got);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) break;
    got += static_cast<std::size_t>(r);
  }
  ::close(fd);
  if (got != kKeyBytes) {
    sodium_memzero(b, sizeof b);
    throw KeyError("the key file '" + path + "' could not be read as 32 bytes");
  }
  const LinkKey k = makeKey(b);
  sodium_memzero(b, sizeof b);
  return k;
}

LinkKey randomKey() {
  initCrypto();
  std::uint8_t b[kKeyBytes];
  randombytes_buf(b, sizeof b);
  const LinkKey k = makeKey(b);
  sodium_memzero(b, sizeof b);
  return k;
}

LinkKey generateKeyFile(const std::string& path) {
  if (path.empty()) throw KeyError("no key file given (an empty path)");
  const LinkKey k = randomKey();
  const std::uint8_t* b = k.bytes.data();
  constexpr std::size_t kSize = kKeyBytes;
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC | O_NOFOLLOW, 0600);
  if (fd < 0) throw KeyError(sysError("cannot create the key file", tmp));
  bool ok = ::fchmod(fd, 0600) == 0;  // whatever the umask
  std::size_t put = 0;
  while (ok && put < kSize) {
    const ssize_t w = ::write(fd, b + put, kSize - put);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0)
      ok = false;
    else
      put += static_cast<std::size_t>(w);
  }
  ok = ok && ::fsync(fd) == 0;
  ok = (::close(fd) == 0) && ok;
  if (!ok || std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string e = sysError("cannot write the key file", path);
    std::remove(tmp.c_str());
    throw KeyError(e);
  }
  return k;
}

std::uint64_t randomNonZero64() {
  initCrypto();
  std::uint64_t v = 0;
  while (v == 0) randombytes_buf(&v, sizeof v);
  return v;
}

}  // namespace rig_rt
