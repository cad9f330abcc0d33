// The secret files a client or server reads (token, PEMs) are bounded before they are read:
// a device that never ends, a folder or a token too long for a call's metadata is refused
// naming the option and the file.
#include "reach/common/rpc_security.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <stdexcept>
#include <string>

namespace reach::rpc {
namespace {

void expectRefused(const std::function<void()>& read, const std::string& words) {
  try {
    read();
    ADD_FAILURE() << "read (expected: " << words << ")";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
  }
}

class SecretFiles : public ::testing::Test {
 protected:
  void SetUp() override { std::filesystem::create_directories(dir_); }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    const std::string path = (dir_ / name).string();
    std::ofstream(path, std::ios::binary) << text;
    return path;
  }
  const std::filesystem::path dir_ =
      std::filesystem::temp_directory_path() / ("reach_secrets_" + std::to_string(::getpid()));
};

TEST_F(SecretFiles, ATokenFileLoadsTrimmed) {
  const std::string token(64, 'a');
  EXPECT_EQ(loadToken(write("token", token + "\n")), token);
}

TEST_F(SecretFiles, DevicesThatNeverEndAreReadOnlyToTheLimit) {
  if (!std::filesystem::exists("/dev/zero")) GTEST_SKIP() << "no /dev/zero";
  expectRefused([] { readSecretFile("/dev/zero", "--tls-ca"); },
                "--tls-ca /dev/zero: over 1 MiB, not a PEM or token");
}

TEST_F(SecretFiles, AFolderOrAnEmptyFileIsRefusedNamingTheOption) {
  expectRefused([&] { readSecretFile(dir_.string(), "--tls-cert"); },
                "--tls-cert " + dir_.string() + ": a folder");
  expectRefused([&] { readSecretFile(write("empty", ""), "--tls-key"); }, "the file is empty");
}

TEST_F(SecretFiles, TokensLongerThanMetadataMayCarryAreRefused) {
  const std::string path = write("long-token", std::string(1025, 'b'));
  expectRefused([&] { loadToken(path); }, "the token has 1025 characters, more than the 1024");
  EXPECT_EQ(loadToken(write("longest", std::string(1024, 'c'))).size(), 1024u);
}

// A name that starts with "127." is not loopback: DNS may point it anywhere.
TEST(LoopbackHosts, OnlyLiteralsOf127Slash8LocalhostAndIpv6Loopback) {
  for (const char* host : {"127.0.0.1", "127.255.0.9", "localhost", "[::1]", "::1"})
    EXPECT_TRUE(isLoopbackHost(host)) << host;
  for (const char* host : {"127.0.0.1.evil.example", "127.evil.example", "127.0.0.256", "127.0.0",
                           "127.0.0.1.", "127.0.0.-1", "127.0.0.+1", "127.0.0.0001", "127..0.1",
                           "0.0.0.0", "128.0.0.1", "evil.example", "localhost.evil.example", ""})
    EXPECT_FALSE(isLoopbackHost(host)) << host;
}

}  // namespace
}  // namespace reach::rpc
