#include "reach/common/child_process.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>

namespace reach {
namespace {

using namespace std::chrono_literals;

// True while a process with this pid exists (a zombie counts).
bool processExists(pid_t pid) { return ::kill(pid, 0) == 0; }

TEST(ChildProcessTest, ExitCodeAndOutputLines) {
  auto child = ChildProcess::start("sh", {"-c", "echo one; echo two; exit 7"});
  ASSERT_TRUE(child->wait(10s).has_value());
  EXPECT_EQ(*child->exitStatus(), 7);
  const auto lines = child->output();
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0], "one");
  EXPECT_EQ(lines[1], "two");
}

// A usage-error test once read the output right after the exit and missed the message: the
// reader had not drained the pipe yet. Once the exit is seen, every line is there.
TEST(ChildProcessTest, OutputIsCompleteOnceTheExitIsSeen) {
  for (int run = 0; run < 20; ++run) {
    auto child = ChildProcess::start("sh", {"-c", "seq 1 1500; echo last"});
    ASSERT_TRUE(child->wait(10s).has_value());
    const auto lines = child->output();
    ASSERT_EQ(lines.size(), 1501u) << "run " << run;
    EXPECT_EQ(lines.back(), "last");
  }
}

TEST(ChildProcessTest, WaitForLineFindsPrefixAndSkipsOthers) {
  auto child = ChildProcess::start(
      "sh", {"-c", "echo noise; echo 'port: 1234'; echo more; echo 'port: 99'; sleep 30"});
  const auto first = child->waitForLine("port: ", 10s);
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(*first, "port: 1234");
  const auto second = child->waitForLine("port: ", 10s);
  ASSERT_TRUE(second.has_value());
  EXPECT_EQ(*second, "port: 99");
  EXPECT_TRUE(child->running());
}

TEST(ChildProcessTest, WaitForLineTimesOut) {
  auto child = ChildProcess::start("sleep", {"30"});
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(child->waitForLine("never", 200ms).has_value());
  const auto waited = std::chrono::steady_clock::now() - t0;
  EXPECT_GE(waited, 190ms);
  EXPECT_LT(waited, 5s);
}

TEST(ChildProcessTest, WaitForLineReturnsAtEofWithoutMatch) {
  auto child = ChildProcess::start("sh", {"-c", "echo hello"});
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(child->waitForLine("nope", 20s).has_value());
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 10s);
}

TEST(ChildProcessTest, TerminateEndsWithSigterm) {
  auto child = ChildProcess::start("sleep", {"30"});
  EXPECT_TRUE(child->running());
  EXPECT_EQ(child->terminate(5s), 128 + SIGTERM);
  EXPECT_FALSE(child->running());
}

TEST(ChildProcessTest, TerminateFallsBackToSigkill) {
  auto child =
      ChildProcess::start("sh", {"-c", "trap '' TERM; echo ready; while :; do sleep 1; done"});
  ASSERT_TRUE(child->waitForLine("ready", 10s).has_value());
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(child->terminate(300ms), 128 + SIGKILL);
  EXPECT_GE(std::chrono::steady_clock::now() - t0, 250ms);
}

TEST(ChildProcessTest, KillReapsAndLeavesNoZombie) {
  auto child = ChildProcess::start("sleep", {"30"});
  const pid_t pid = child->pid();
  EXPECT_EQ(child->kill(), 128 + SIGKILL);
  EXPECT_FALSE(processExists(pid));  // reaped: not even a zombie is left
  EXPECT_EQ(::waitpid(pid, nullptr, WNOHANG), -1);
}

TEST(ChildProcessTest, DestructorStopsChildAndItsGroup) {
  pid_t pid = 0;
  pid_t grandchild = 0;
  {
    auto child = ChildProcess::start("sh", {"-c", "sleep 30 & echo $!; wait"});
    const auto line = child->waitForLine("", 10s);
    ASSERT_TRUE(line.has_value());
    grandchild = std::stoi(*line);
    pid = child->pid();
    EXPECT_TRUE(processExists(grandchild));
  }
  EXPECT_FALSE(processExists(pid));
  // The grandchild was killed with the group; init reaps it shortly after.
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (processExists(grandchild) && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_FALSE(processExists(grandchild));
}

TEST(ChildProcessTest, OnLineCallbackSeesEveryLineAndLargeOutputDoesNotBlock) {
  std::atomic<int> seen{0};
  ChildProcess::Options options;
  options.on_line = [&](std::string_view) { ++seen; };
  options.max_recorded_lines = 10;
  // 20000 lines (> a 64 KiB pipe) before the marker: the reader must keep draining.
  auto child = ChildProcess::start(
      "sh", {"-c", "i=0; while [ $i -lt 20000 ]; do echo line$i; i=$((i+1)); done; echo done"},
      options);
  ASSERT_TRUE(child->waitForLine("done", 60s).has_value());
  EXPECT_EQ(child->wait(10s), 0);
  EXPECT_EQ(seen.load(), 20001);
  EXPECT_EQ(child->output().size(), 10u);
  EXPECT_EQ(child->output().back(), "done");
}

// PR_SET_PDEATHSIG follows the starting thread: here that thread ends at once.
TEST(ChildProcessTest, KillWithParentEndsChildWithItsStartingThread) {
  std::unique_ptr<ChildProcess> child;
  ChildProcess::Options options;
  options.kill_with_parent = true;
  std::thread([&] { child = ChildProcess::start("sleep", {"30"}, options); }).join();
  ASSERT_TRUE(child->wait(5s).has_value());
  EXPECT_EQ(*child->exitStatus(), 128 + SIGKILL);
}

TEST(ChildProcessTest, MissingExecutableThrows) {
  EXPECT_THROW(ChildProcess::start("/nonexistent/binary", {}), std::runtime_error);
  EXPECT_THROW(ChildProcess::start("no-such-program-reach", {}), std::runtime_error);
}

TEST(ChildProcessTest, StartLocalReachServerReportsPort) {
  auto server = startLocalReachServer(REACH_SERVER_BIN, {"--threads", "1"}, 60s);
  EXPECT_GT(server.port, 0);
  EXPECT_EQ(server.address, "127.0.0.1:" + std::to_string(server.port));
  EXPECT_TRUE(server.process->running());
  EXPECT_EQ(server.process->terminate(10s), 0);  // a clean shutdown on SIGTERM
}

TEST(ChildProcessTest, StartLocalReachServerFailsWithOutput) {
  try {
    // echo prints its arguments (with the added --listen) and exits: no address line.
    startLocalReachServer("echo", {"not-a-server"}, 10s);
    FAIL() << "expected a throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("not-a-server"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace reach
