#pragma once
// A throwaway PKI for the TLS tests, made with the openssl command line in a fresh
// temporary directory that is removed again: a CA, a server certificate for localhost,
// 127.0.0.1 and reach.test, a client certificate, and a second CA with a client certificate
// of its own.
#include <filesystem>
#include <string>

namespace reach::testing {

// True when the openssl command line tool can be run.
bool opensslAvailable();

class TestCerts {
 public:
  // Throws std::runtime_error with openssl's output when a step fails.
  TestCerts();
  ~TestCerts();
  TestCerts(const TestCerts&) = delete;
  TestCerts& operator=(const TestCerts&) = delete;

  // Writes content to a file in the directory; returns its path.
  std::string write(const std::string& name, const std::string& content) const;

  // File paths.
  std::string ca, server_cert, server_key, client_cert, client_key;
  std::string other_ca, foreign_client_cert, foreign_client_key;  // signed by other_ca

 private:
  std::filesystem::path dir_;
};

}  // namespace reach::testing
