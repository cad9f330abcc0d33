#include "reach/common/rpc_security.h"

#include <charconv>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

namespace reach::rpc {
namespace {

// A token file or a PEM is a few kB; anything far larger is the wrong file.
constexpr std::size_t kMaxSecretFileBytes = 1 << 20;
// A token travels in every call's metadata, which gRPC limits to 8 KiB in all; `openssl rand
// -hex 32` makes 64 characters.
constexpr std::size_t kMaxTokenLength = 1024;

std::string_view trimmed(std::string_view s) {
  while (!s.empty() &&
         (s.back() == '\n' || s.back() == '\r' || s.back() == ' ' || s.back() == '\t'))
    s.remove_suffix(1);
  return s;
}

// "127.a.b.c", each part 0..255 in decimal: not a name that only starts with "127." (DNS can
// point 127.0.0.1.example.com anywhere).
bool isLoopbackIpv4(std::string_view host) {
  if (!host.starts_with("127.")) return false;
  const char* at = host.data();
  const char* const end = at + host.size();
  for (int part = 0; part < 4; ++part) {
    unsigned value = 0;
    const auto [next, error] = std::from_chars(at, end, value);
    if (error != std::errc() || value > 255 || next - at > 3) return false;
    at = next;
    if (part < 3 && (at == end || *at++ != '.')) return false;
  }
  return at == end;
}

}  // namespace

void ClientSecurity::validate() const {
  if (tls_cert_file.empty() != tls_key_file.empty()) {
    throw std::invalid_argument("a client certificate needs both --tls-cert and --tls-key");
  }
  if (!tls() && (!tls_cert_file.empty() || !tls_server_name.empty())) {
    throw std::invalid_argument(
        "--tls-cert, --tls-key and --tls-server-name need --tls-ca (the CA that signed the "
        "server's certificate), which turns TLS on");
  }
}

std::string readSecretFile(const std::string& path, std::string_view option) {
  const std::string where = std::string(option) + " " + path;
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw std::runtime_error(where + ": a folder");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(where + ": cannot read the file");
  // One byte past the limit and no more: a pipe is fine (--token-file <(...)), but a device
  // such as /dev/zero never ends.
  std::string s(kMaxSecretFileBytes + 1, '\0');
  in.read(s.data(), static_cast<std::streamsize>(s.size()));
  s.resize(static_cast<std::size_t>(in.gcount()));
  if (s.empty()) throw std::runtime_error(where + ": the file is empty");
  if (s.size() > kMaxSecretFileBytes) {
    throw std::runtime_error(where + ": over 1 MiB, not a PEM or token");
  }
  return s;
}

void checkToken(std::string_view token, std::string_view source) {
  if (token.size() < kMinTokenLength) {
    throw std::runtime_error(std::string(source) + ": the token has " +
                             std::to_string(token.size()) + " characters, at least " +
                             std::to_string(kMinTokenLength) +
                             " are needed (make one with: openssl rand -hex 32)");
  }
  if (token.size() > kMaxTokenLength) {
    throw std::runtime_error(std::string(source) + ": the token has " +
                             std::to_string(token.size()) + " characters, more than the " +
                             std::to_string(kMaxTokenLength) + " a call's metadata may carry");
  }
  for (char c : token) {
    if (c <= ' ' || c > '~') {
      throw std::runtime_error(std::string(source) +
                               ": the token may hold only printable ASCII without spaces");
    }
  }
}

std::string loadToken(const std::string& token_file) {
  if (!token_file.empty()) {
    const std::string text = readSecretFile(token_file, "--token-file");
    const std::string_view token = trimmed(text);
    checkToken(token, "--token-file " + token_file);
    return std::string(token);
  }
  const char* env = std::getenv(kTokenEnv);
  if (env == nullptr || *env == '\0') return {};
  const std::string_view token = trimmed(env);
  checkToken(token, kTokenEnv);
  return std::string(token);
}

bool isLoopbackHost(std::string_view host) {
  return host == "localhost" || host == "[::1]" || host == "::1" || isLoopbackIpv4(host);
}

HostPort splitListen(const std::string& listen) {
  const auto colon = listen.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == listen.size()) {
    throw std::runtime_error("--listen '" + listen + "' is not HOST:PORT (e.g. 127.0.0.1:50051)");
  }
  HostPort hp{listen.substr(0, colon), 0};
  try {
    std::size_t used = 0;
    hp.port = std::stoi(listen.substr(colon + 1), &used);
    if (used != listen.size() - colon - 1) throw std::invalid_argument("trailing characters");
  } catch (const std::exception&) {
    throw std::runtime_error("--listen '" + listen + "' has no numeric port");
  }
  if (hp.port < 0 || hp.port > 65535) {
    throw std::runtime_error("--listen port " + std::to_string(hp.port) + " is not in 0..65535");
  }
  return hp;
}

bool constantTimeEqual(std::string_view given, std::string_view expected) {
  // volatile: the loop must not be cut short at the first difference by the optimiser.
  volatile unsigned char diff = given.size() == expected.size() ? 0 : 1;
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const char g = i < given.size() ? given[i] : '\0';
    diff = diff | static_cast<unsigned char>(g ^ expected[i]);
  }
  return diff == 0;
}

}  // namespace reach::rpc
