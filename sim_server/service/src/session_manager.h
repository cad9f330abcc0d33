#pragma once
// Owns the live sessions: a limit, ids nobody can guess, a mutex per session and idle
// expiry by a reaper thread. Sessions are shared_ptr so that a call in flight keeps its
// session alive even if it is closed or expires meanwhile.
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "reach/sim/geometry.h"
#include "reach/sim/sim_world.h"

namespace reach::service {

using Clock = std::chrono::steady_clock;

struct Session {
  explicit Session(std::string session_id, std::unique_ptr<sim::SimWorld> sim_world)
      : id(std::move(session_id)), world(std::move(sim_world)) {}
  const std::string id;
  std::mutex mu;  // serialises every use of world and shapes
  std::unique_ptr<sim::SimWorld> world;
  std::vector<sim::PosedShape> shapes;  // scratch for the camera, reused
  std::atomic<Clock::rep> last_used{Clock::now().time_since_epoch().count()};

  void touch() { last_used.store(Clock::now().time_since_epoch().count()); }
};

class SessionManager {
 public:
  enum class Lookup { kFound, kUnknown, kExpired };
  struct Found {
    std::shared_ptr<Session> session;
    Lookup lookup = Lookup::kUnknown;
  };

  // idle_timeout <= 0 disables expiry.
  SessionManager(std::size_t max_sessions, std::chrono::milliseconds idle_timeout);
  ~SessionManager();
  SessionManager(const SessionManager&) = delete;
  SessionManager& operator=(const SessionManager&) = delete;

  // nullptr when the limit is reached.
  std::shared_ptr<Session> add(std::unique_ptr<sim::SimWorld> world);
  // Marks the session as used now.
  Found find(const std::string& id);
  bool close(const std::string& id);
  std::size_t size() const;
  std::size_t maxSessions() const { return max_sessions_; }
  std::chrono::milliseconds idleTimeout() const { return idle_timeout_; }
  // Removes sessions idle for longer than the timeout; public so tests need not sleep.
  void reapExpired(Clock::time_point now);

 private:
  std::string newId();
  void reaperLoop();
  void rememberExpired(const std::string& id);

  const std::size_t max_sessions_;
  const std::chrono::milliseconds idle_timeout_;
  mutable std::mutex mu_;
  std::unordered_map<std::string, std::shared_ptr<Session>> sessions_;
  // Recently expired ids, so that a late client is told why its session is gone.
  std::deque<std::string> expired_order_;
  std::unordered_set<std::string> expired_;
  std::condition_variable stop_cv_;
  bool stopping_ = false;
  std::thread reaper_;
};

}  // namespace reach::service
