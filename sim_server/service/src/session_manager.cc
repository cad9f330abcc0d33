#include "session_manager.h"

#include <algorithm>
#include <array>
#include <cstdio>
#include <random>

namespace reach::service {
namespace {
constexpr std::size_t kExpiredMemory = 4096;
}

SessionManager::SessionManager(std::size_t max_sessions, std::chrono::milliseconds idle_timeout)
    : max_sessions_(max_sessions), idle_timeout_(idle_timeout) {
  if (idle_timeout_.count() > 0) reaper_ = std::thread([this] { reaperLoop(); });
}

SessionManager::~SessionManager() {
  {
    std::lock_guard lock(mu_);
    stopping_ = true;
  }
  stop_cv_.notify_all();
  if (reaper_.joinable()) reaper_.join();
}

std::string SessionManager::newId() {
  // Ids are capabilities: drawn from the OS entropy source, never from a session seed.
  std::random_device rd;
  std::array<char, 33> hex{};
  for (int i = 0; i < 4; ++i) {
    std::snprintf(hex.data() + 8 * i, 9, "%08x", static_cast<unsigned>(rd()));
  }
  return std::string(hex.data(), 32);
}

std::shared_ptr<Session> SessionManager::add(std::unique_ptr<sim::SimWorld> world) {
  std::lock_guard lock(mu_);
  if (sessions_.size() >= max_sessions_) return nullptr;
  std::string id = newId();
  while (sessions_.count(id) || expired_.count(id)) id = newId();
  auto session = std::make_shared<Session>(id, std::move(world));
  sessions_.emplace(std::move(id), session);
  return session;
}

SessionManager::Found SessionManager::find(const std::string& id) {
  std::lock_guard lock(mu_);
  const auto it = sessions_.find(id);
  if (it == sessions_.end()) {
    return {nullptr, expired_.count(id) ? Lookup::kExpired : Lookup::kUnknown};
  }
  it->second->touch();
  return {it->second, Lookup::kFound};
}

bool SessionManager::close(const std::string& id) {
  std::shared_ptr<Session> doomed;  // destroyed outside the lock: a world is not free to free
  std::lock_guard lock(mu_);
  const auto it = sessions_.find(id);
  if (it == sessions_.end()) return false;
  doomed = std::move(it->second);
  sessions_.erase(it);
  return true;
}

std::size_t SessionManager::size() const {
  std::lock_guard lock(mu_);
  return sessions_.size();
}

void SessionManager::rememberExpired(const std::string& id) {
  expired_.insert(id);
  expired_order_.push_back(id);
  if (expired_order_.size() > kExpiredMemory) {
    expired_.erase(expired_order_.front());
    expired_order_.pop_front();
  }
}

void SessionManager::reapExpired(Clock::time_point now) {
  if (idle_timeout_.count() <= 0) return;
  std::vector<std::shared_ptr<Session>> doomed;
  {
    std::lock_guard lock(mu_);
    for (auto it = sessions_.begin(); it != sessions_.end();) {
      Session& s = *it->second;
      const Clock::time_point last{Clock::duration{s.last_used.load()}};
      // A session whose mutex is held is in use right now, however long ago it was found.
      const bool idle = now - last > idle_timeout_;
      std::unique_lock in_use(s.mu, std::try_to_lock);
      if (idle && in_use.owns_lock()) {
        in_use.unlock();
        rememberExpired(it->first);
        doomed.push_back(std::move(it->second));
        it = sessions_.erase(it);
      } else {
        ++it;
      }
    }
  }
}

void SessionManager::reaperLoop() {
  const auto period = std::clamp<std::chrono::milliseconds>(
      idle_timeout_ / 4, std::chrono::milliseconds(50), std::chrono::milliseconds(5000));
  std::unique_lock lock(mu_);
  while (!stopping_) {
    stop_cv_.wait_for(lock, period, [&] { return stopping_; });
    if (stopping_) break;
    lock.unlock();
    reapExpired(Clock::now());
    lock.lock();
  }
}

}  // namespace reach::service
