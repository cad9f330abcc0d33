#pragma once
// Errors the simulation core reports to its callers; the gRPC layer maps the code onto a
// status. A call that throws leaves the world exactly as it was.
#include <stdexcept>
#include <string>

namespace reach::sim {

class SimError : public std::runtime_error {
 public:
  enum class Code { kInvalidArgument, kFailedPrecondition, kOutOfRange, kInternal };
  SimError(Code code, const std::string& message) : std::runtime_error(message), code_(code) {}
  Code code() const { return code_; }

 private:
  Code code_;
};

}  // namespace reach::sim
