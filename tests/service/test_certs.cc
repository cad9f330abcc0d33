#include "test_certs.h"

#include <stdlib.h>

#include <chrono>
#include <fstream>
#include <stdexcept>
#include <vector>

#include "reach/common/child_process.h"

namespace reach::testing {
namespace {

using namespace std::chrono_literals;

// Runs openssl with args; returns its exit status and output (stdout and stderr).
int runOpenssl(const std::vector<std::string>& args, std::string* output) {
  ChildProcess::Options options;
  options.capture_stderr = true;
  auto child = ChildProcess::start("openssl", args, options);
  const auto status = child->wait(20s);
  if (!status) child->kill();
  if (output) {
    for (const auto& line : child->output()) *output += line + "\n";
  }
  return status.value_or(-1);
}

void openssl(const std::vector<std::string>& args) {
  std::string output;
  if (runOpenssl(args, &output) != 0) {
    std::string cmd = "openssl";
    for (const auto& a : args) cmd += " " + a;
    throw std::runtime_error(cmd + " failed:\n" + output);
  }
}

// The request section of an openssl config: only the subject, so the system openssl.cnf
// does not matter.
std::string requestConfig(const std::string& cn, const std::string& extensions) {
  return "[req]\ndistinguished_name = dn\nprompt = no\n" +
         (extensions.empty() ? std::string() : "x509_extensions = ext\n") + "[dn]\nCN = " + cn +
         "\n" + (extensions.empty() ? std::string() : "[ext]\n" + extensions);
}

const std::vector<std::string> kNewEcKey = {"-newkey", "ec", "-pkeyopt",
                                            "ec_paramgen_curve:prime256v1", "-nodes"};

void makeCa(const TestCerts& c, const std::string& name, const std::string& key,
            const std::string& pem) {
  const std::string cfg =
      c.write(name + ".cnf", requestConfig(name,
                                           "basicConstraints = critical, CA:TRUE\n"
                                           "keyUsage = critical, keyCertSign, cRLSign\n"
                                           "subjectKeyIdentifier = hash\n"));
  std::vector<std::string> args = {"req", "-x509"};
  args.insert(args.end(), kNewEcKey.begin(), kNewEcKey.end());
  args.insert(args.end(), {"-keyout", key, "-out", pem, "-days", "2", "-config", cfg});
  openssl(args);
}

void makeLeaf(const TestCerts& c, const std::string& ca, const std::string& name,
              const std::string& extensions, const std::string& serial, const std::string& key,
              const std::string& pem) {
  const std::string cfg = c.write(name + ".cnf", requestConfig(name, ""));
  const std::string csr = c.write(name + ".csr", "");
  const std::string ext = c.write(name + ".ext", extensions);
  std::vector<std::string> req = {"req", "-new"};
  req.insert(req.end(), kNewEcKey.begin(), kNewEcKey.end());
  req.insert(req.end(), {"-keyout", key, "-out", csr, "-config", cfg});
  openssl(req);
  openssl({"x509", "-req", "-in", csr, "-CA", ca, "-CAkey", ca + ".key", "-set_serial", serial,
           "-days", "2", "-extfile", ext, "-out", pem});
}

}  // namespace

bool opensslAvailable() {
  try {
    return runOpenssl({"version"}, nullptr) == 0;
  } catch (const std::exception&) {
    return false;
  }
}

TestCerts::TestCerts() {
  std::string pattern = (std::filesystem::temp_directory_path() / "reach-certs-XXXXXX").string();
  if (::mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
  dir_ = pattern;
  ca = (dir_ / "ca.pem").string();
  server_cert = (dir_ / "server.pem").string();
  server_key = (dir_ / "server.key").string();
  client_cert = (dir_ / "client.pem").string();
  client_key = (dir_ / "client.key").string();
  other_ca = (dir_ / "other-ca.pem").string();
  foreign_client_cert = (dir_ / "stranger.pem").string();
  foreign_client_key = (dir_ / "stranger.key").string();
  makeCa(*this, "reach-test-ca", ca + ".key", ca);
  makeCa(*this, "other-ca", other_ca + ".key", other_ca);
  makeLeaf(*this, ca, "localhost",
           "basicConstraints = CA:FALSE\nkeyUsage = critical, digitalSignature\n"
           "extendedKeyUsage = serverAuth\n"
           "subjectAltName = DNS:localhost, DNS:reach.test, IP:127.0.0.1\n",
           "2", server_key, server_cert);
  const std::string client_ext =
      "basicConstraints = CA:FALSE\nkeyUsage = critical, digitalSignature\n"
      "extendedKeyUsage = clientAuth\n";
  makeLeaf(*this, ca, "reach-agent", client_ext, "3", client_key, client_cert);
  makeLeaf(*this, other_ca, "stranger", client_ext, "4", foreign_client_key, foreign_client_cert);
}

TestCerts::~TestCerts() {
  std::error_code ignored;
  std::filesystem::remove_all(dir_, ignored);
}

std::string TestCerts::write(const std::string& name, const std::string& content) const {
  const auto path = dir_ / name;
  std::ofstream(path, std::ios::binary) << content;
  return path.string();
}

}  // namespace reach::testing
