#pragma once
// One reach-server per test suite (starting one takes a moment), with a client for it.
#include <gtest/gtest.h>

#include <memory>

#include "server_process.h"
#include "test_client.h"

namespace reach::testing {

class SharedServerTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    server_ = std::make_unique<ServerProcess>(std::vector<std::string>{"--max-sessions", "32"});
  }
  static void TearDownTestSuite() { server_.reset(); }
  void SetUp() override {
    ASSERT_TRUE(server_ && server_->running()) << "the shared server is not running";
    client_ = std::make_unique<Client>(server_->address());
  }
  Client& client() { return *client_; }
  static ServerProcess& server() { return *server_; }

 private:
  static inline std::unique_ptr<ServerProcess> server_;
  std::unique_ptr<Client> client_;
};

inline const std::vector<double> kZero(6, 0.0);

}  // namespace reach::testing
