#include "reach/rl/replay_buffer.h"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

namespace reach::rl {
namespace {

void allocate(TransitionDims d, int n, MatR& obs, MatR& achieved, MatR& desired, MatR& action,
              MatR& next_obs, MatR& next_achieved, VecR& reward, VecR& terminated, VecR& success) {
  obs = MatR::Zero(d.obs, n);
  next_obs = MatR::Zero(d.obs, n);
  achieved = MatR::Zero(d.goal, n);
  next_achieved = MatR::Zero(d.goal, n);
  desired = MatR::Zero(d.goal, n);
  action = MatR::Zero(d.action, n);
  reward = VecR::Zero(n);
  terminated = VecR::Zero(n);
  success = VecR::Zero(n);
}

void growCols(MatR& m, int n) { m.conservativeResize(Eigen::NoChange, n); }

}  // namespace

EpisodeBuffer::EpisodeBuffer(TransitionDims dims, int reserve_steps) : dims_(dims) {
  allocate(dims, std::max(1, reserve_steps), obs, achieved, desired, action, next_obs,
           next_achieved, reward, terminated, success);
  pixels.resize(static_cast<std::size_t>(obs.cols()) * dims.pixels);
}

void EpisodeBuffer::grow(int steps) {
  for (MatR* m : {&obs, &achieved, &desired, &action, &next_obs, &next_achieved}) {
    growCols(*m, steps);
  }
  for (VecR* v : {&reward, &terminated, &success}) v->conservativeResize(steps);
  pixels.resize(static_cast<std::size_t>(steps) * dims_.pixels);
}

void EpisodeBuffer::append(const ConstMatRef<Real>& o, const ConstMatRef<Real>& ag,
                           const ConstMatRef<Real>& dg, const ConstMatRef<Real>& a, Real r,
                           const ConstMatRef<Real>& o2, const ConstMatRef<Real>& ag2, bool term,
                           bool succ, const std::uint8_t* frame) {
  if ((frame != nullptr) != (dims_.pixels > 0)) {
    throw std::invalid_argument("EpisodeBuffer: a frame with every observation, or none");
  }
  if (length_ == obs.cols()) grow(2 * length_);
  const int t = length_++;
  obs.col(t) = o;
  achieved.col(t) = ag;
  desired.col(t) = dg;
  action.col(t) = a;
  next_obs.col(t) = o2;
  next_achieved.col(t) = ag2;
  reward(t) = r;
  terminated(t) = term ? 1 : 0;
  success(t) = succ ? 1 : 0;
  if (frame)
    std::copy(frame, frame + dims_.pixels, pixels.data() + std::size_t{1} * t * dims_.pixels);
}

ReplayBuffer::ReplayBuffer(TransitionDims dims, int capacity) : dims_(dims), capacity_(capacity) {
  if (capacity < 1) throw std::invalid_argument("replay capacity must be positive");
  allocate(dims, capacity, obs, achieved, desired, action, next_obs, next_achieved, reward,
           terminated, success);
  pixels.resize(static_cast<std::size_t>(capacity) * dims.pixels);
  ep_start_.assign(capacity, 0);
  ep_len_.assign(capacity, 0);
}

void ReplayBuffer::invalidateEpisodeAt(int i) {
  const int start = ep_start_[i], len = ep_len_[i];
  for (int t = 0; t < len; ++t) {
    const int j = slot(start, t);
    if (ep_len_[j] > 0) --valid_count_;
    ep_len_[j] = 0;
  }
}

void ReplayBuffer::addEpisode(const EpisodeBuffer& ep) {
  const int len = ep.length();
  if (len == 0) return;
  if (len > capacity_) throw std::invalid_argument("episode longer than the replay buffer");
  const int start = pos_;
  for (int t = 0; t < len; ++t) {
    const int j = slot(start, t);
    if (ep_len_[j] > 0) invalidateEpisodeAt(j);
  }
  for (int t = 0; t < len; ++t) {
    const int j = slot(start, t);
    obs.col(j) = ep.obs.col(t);
    achieved.col(j) = ep.achieved.col(t);
    desired.col(j) = ep.desired.col(t);
    action.col(j) = ep.action.col(t);
    next_obs.col(j) = ep.next_obs.col(t);
    next_achieved.col(j) = ep.next_achieved.col(t);
    reward(j) = ep.reward(t);
    terminated(j) = ep.terminated(t);
    success(j) = ep.success(t);
    if (dims_.pixels > 0) {
      const std::size_t bytes = dims_.pixels;
      std::copy_n(ep.pixels.data() + t * bytes, bytes, pixels.data() + j * bytes);
    }
    ep_start_[j] = start;
    ep_len_[j] = len;
  }
  valid_count_ += len;
  pos_ = slot(start, len);
  size_ = std::min(capacity_, size_ + len);
  ++episodes_added_;
}

void ReplayBuffer::save(nn::BinaryWriter& w) const {
  w.tag("replay");
  w.pod(capacity_);
  w.pod(pos_);
  w.pod(size_);
  w.pod(valid_count_);
  w.pod(episodes_added_);
  for (const MatR* m : {&obs, &achieved, &desired, &action, &next_obs, &next_achieved}) {
    w.matrix(*m);
  }
  for (const VecR* v : {&reward, &terminated, &success}) w.vector(*v);
  for (int i = 0; i < capacity_; ++i) {
    w.pod(ep_start_[i]);
    w.pod(ep_len_[i]);
  }
  // Frames only for agents that have them: other checkpoints keep their format.
  if (dims_.pixels > 0) {
    w.pod(static_cast<std::int64_t>(pixels.size()));
    w.raw(pixels.data(), pixels.size());
  }
}

void ReplayBuffer::load(nn::BinaryReader& r) {
  try {
    read(r);
    checkLoaded(r);
  } catch (...) {
    // Never half-loaded: an agent that goes on after a failed load samples an empty ring.
    pos_ = size_ = valid_count_ = 0;
    episodes_added_ = 0;
    std::fill(ep_start_.begin(), ep_start_.end(), 0);
    std::fill(ep_len_.begin(), ep_len_.end(), 0);
    throw;
  }
}

void ReplayBuffer::read(nn::BinaryReader& r) {
  r.expectTag("replay");
  if (r.pod<int>() != capacity_) throw std::runtime_error("checkpoint: replay capacity differs");
  pos_ = r.pod<int>();
  size_ = r.pod<int>();
  valid_count_ = r.pod<int>();
  episodes_added_ = r.pod<std::int64_t>();
  for (MatR* m : {&obs, &achieved, &desired, &action, &next_obs, &next_achieved}) r.matrix(*m);
  for (VecR* v : {&reward, &terminated, &success}) r.vector(*v);
  for (int i = 0; i < capacity_; ++i) {
    ep_start_[i] = r.pod<std::int32_t>();
    ep_len_[i] = r.pod<std::int32_t>();
  }
  if (dims_.pixels > 0) {
    if (r.pod<std::int64_t>() != static_cast<std::int64_t>(pixels.size())) {
      throw std::runtime_error("checkpoint: replay frames differ in size");
    }
    r.raw(pixels.data(), pixels.size());
  }
}

// The ring's positions index the slots and HER walks episodes through them, so each must
// be what addEpisode could have left: a slot outside the ring, or one outside its own
// episode, would be read out of bounds; no valid slot below size() would make sampling spin.
void ReplayBuffer::checkLoaded(const nn::BinaryReader& r) const {
  const auto range = [&](const char* what, std::int64_t v, std::int64_t lo, std::int64_t hi) {
    if (v < lo || v > hi) {
      r.fail(std::string(what) + " " + std::to_string(v) + " outside [" + std::to_string(lo) +
             ", " + std::to_string(hi) + "]");
    }
  };
  range("position", pos_, 0, capacity_ - 1);
  range("size", size_, 0, capacity_);
  // Until the ring is full it fills from slot 0, so the next episode goes where size() ends;
  // anywhere else it would be stored past size(), where sampling never looks.
  if (size_ < capacity_ && pos_ != size_) {
    r.fail("position " + std::to_string(pos_) + " of a ring filled to " + std::to_string(size_) +
           " (the two are equal until it is full)");
  }
  range("episodes added", episodes_added_, 0, std::numeric_limits<std::int64_t>::max());
  int valid = 0;
  for (int i = 0; i < capacity_; ++i) {
    const std::int64_t start = ep_start_[i], len = ep_len_[i];
    const std::int64_t max_len = i < size_ ? capacity_ : 0;  // slots past size() were never used
    if (start < 0 || start >= capacity_ || len < 0 || len > max_len ||
        (len > 0 && (i - start + capacity_) % capacity_ >= len)) {
      r.fail("slot " + std::to_string(i) + " of " + std::to_string(size_) +
             " filled claims an episode of " + std::to_string(len) + " steps from slot " +
             std::to_string(start) + ", which cannot hold it");
    }
    valid += len > 0;
  }
  if (valid != valid_count_) {
    r.fail("valid count " + std::to_string(valid_count_) + ", but " + std::to_string(valid) +
           " slots hold an episode");
  }
  for (const VecR* flags : {&terminated, &success}) {
    if (((flags->array() != 0) && (flags->array() != 1)).any()) {
      r.fail("a terminated or success flag is neither 0 nor 1");
    }
  }
}

}  // namespace reach::rl
