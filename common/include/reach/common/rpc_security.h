#pragma once
// How a client proves itself to a reach-server and checks the server: TLS files and the
// shared token. Plain data and file reading, no gRPC (reach/common/rpc_channel.h applies it).
#include <cstddef>
#include <string>
#include <string_view>

namespace reach::rpc {

// The environment variable that may hold the token instead of a --token-file.
inline constexpr const char* kTokenEnv = "REACH_TOKEN";
// The token travels in this metadata entry as "Bearer <token>".
inline constexpr std::string_view kAuthorizationKey = "authorization";
inline constexpr std::string_view kBearerPrefix = "Bearer ";
// Shorter tokens are refused: guessing one must stay out of reach.
inline constexpr std::size_t kMinTokenLength = 16;

struct ClientSecurity {
  std::string tls_ca_file;      // PEM CA that signed the server certificate; set: TLS
  std::string tls_cert_file;    // PEM client certificate chain (servers with --tls-client-ca)
  std::string tls_key_file;     // its PEM private key
  std::string tls_server_name;  // name to verify instead of the address's host
  std::string token;            // sent with every call when set

  bool tls() const { return !tls_ca_file.empty(); }
  // Throws std::invalid_argument for combinations that cannot work.
  void validate() const;
};

// A whole small file (a PEM or a token); throws std::runtime_error naming the option.
std::string readSecretFile(const std::string& path, std::string_view option);

// The token from token_file (trailing whitespace removed), else from $REACH_TOKEN, else
// empty. Throws std::runtime_error when it is shorter than kMinTokenLength or holds
// characters other than printable ASCII without spaces (the HTTP/2 header value).
std::string loadToken(const std::string& token_file);

// True for localhost, 127.0.0.0/8 as a dotted-quad literal (not a name such as
// 127.0.0.1.example.com) and ::1 ([::1]): the addresses a server may listen on by default.
bool isLoopbackHost(std::string_view host);

// A --listen value split at its last colon ("[::1]:50051" keeps the brackets in host).
struct HostPort {
  std::string host;
  int port = 0;  // 0: any free port
};
// Throws std::runtime_error saying what is wrong for anything but HOST:PORT, port 0..65535.
HostPort splitListen(const std::string& listen);

// Compares a secret someone sent with the expected one in time that depends only on the
// expected one's length (no early exit at the first wrong character).
bool constantTimeEqual(std::string_view given, std::string_view expected);

// Throws std::runtime_error (naming where it came from) unless token is acceptable.
void checkToken(std::string_view token, std::string_view source);

}  // namespace reach::rpc
