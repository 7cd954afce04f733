// Key files: generated 0600 with 32 bytes, refused when missing, of the wrong length, or open to
// group/others; the key id is the first 4 bytes of SHA-256(key) (value from Python's hashlib,
// doc/protocol.md).
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "rig_rt/link_key.h"
#include "rig_rt/secure_link.h"

using namespace rig_rt;

namespace {
std::string tmpDir() {
  char t[] = "/tmp/rig_key_testXXXXXX";
  return mkdtemp(t);
}
void writeFile(const std::string& p, const std::string& bytes, mode_t mode) {
  {
    std::ofstream f(p, std::ios::binary);
    f << bytes;
  }
  chmod(p.c_str(), mode);
}
std::string errorOf(const std::string& path) {
  try {
    loadKeyFile(path);
  } catch (const KeyError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(LinkKey, KeyIdIsTheSha256Prefix) {
  std::uint8_t b[32];
  for (int i = 0; i < 32; ++i) b[i] = static_cast<std::uint8_t>(i);
  // hashlib.sha256(bytes(range(32))).hexdigest()[:8]
  EXPECT_EQ(toHex(makeKey(b).id), "630dcd29");
}

TEST(LinkKey, GeneratedFileIs0600With32BytesAndLoads) {
  const std::string d = tmpDir(), p = d + "/k.key";
  const mode_t old = umask(0);  // a permissive umask must not leak into the mode
  const LinkKey k = generateKeyFile(p);
  umask(old);
  struct stat st {};
  ASSERT_EQ(stat(p.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  EXPECT_EQ(st.st_size, 32);
  const LinkKey l = loadKeyFile(p);
  EXPECT_EQ(l.bytes, k.bytes);
  EXPECT_EQ(l.id, k.id);
  // Two keys differ (32 random bytes).
  const LinkKey k2 = generateKeyFile(d + "/k2.key");
  EXPECT_NE(k.bytes, k2.bytes);
}

TEST(LinkKey, RefusesMissingWrongLengthAndOpenFiles) {
  const std::string d = tmpDir();
  EXPECT_NE(errorOf(d + "/none.key").find("cannot open"), std::string::npos);
  writeFile(d + "/short.key", std::string(31, 'a'), 0600);
  EXPECT_NE(errorOf(d + "/short.key").find("31 bytes"), std::string::npos);
  writeFile(d + "/long.key", std::string(33, 'a'), 0600);
  EXPECT_NE(errorOf(d + "/long.key").find("33 bytes"), std::string::npos);
  for (mode_t m : {0644, 0640, 0604, 0660, 0610, 0601}) {
    writeFile(d + "/open.key", std::string(32, 'a'), m);
    const std::string e = errorOf(d + "/open.key");
    EXPECT_NE(e.find("group and others"), std::string::npos) << std::oct << m << ": " << e;
    // The message never holds the key's bytes.
    EXPECT_EQ(e.find("aaaa"), std::string::npos);
  }
  writeFile(d + "/ro.key", std::string(32, 'a'), 0400);
  EXPECT_EQ(errorOf(d + "/ro.key"), "");
  EXPECT_NE(errorOf(d).find("not a regular file"), std::string::npos);
  EXPECT_NE(errorOf("").find("no key file"), std::string::npos);
}

TEST(LinkKey, LinkConfigNeedsAKeyOrExplicitV1) {
  EXPECT_THROW(linkConfigFrom("", false), KeyError);
  const std::string d = tmpDir(), p = d + "/k.key";
  generateKeyFile(p);
  EXPECT_THROW(linkConfigFrom(p, true), KeyError);  // ambiguous
  EXPECT_TRUE(linkConfigFrom(p, false).key.has_value());
  EXPECT_FALSE(linkConfigFrom("", true).key.has_value());
  EXPECT_THROW(LinkEndpoint(LinkConfig{}, LinkEndpoint::Receives::kCommands), KeyError);
}
