#pragma once
// A loopback port that refuses connections: bound but never listening, and held while the
// object lives, so that nothing else takes it meanwhile (a port freed by a stopped server
// could be reused by a concurrent test).
#include <string>

namespace reach::testing {

class DeadPort {
 public:
  DeadPort();  // throws std::runtime_error when no port can be bound
  ~DeadPort();
  DeadPort(const DeadPort&) = delete;
  DeadPort& operator=(const DeadPort&) = delete;

  int port() const { return port_; }
  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }

 private:
  int fd_ = -1;
  int port_ = 0;
};

}  // namespace reach::testing
