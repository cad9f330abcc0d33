#pragma once
// Preallocated ring buffer of goal-env transitions. Whole episodes are appended at once (the
// collector stages each environment's running episode), so an episode always occupies
// consecutive slots (modulo capacity) and HER can look up its future steps. When the ring
// overwrites part of an old episode, the rest of that episode is invalidated so relabelling
// never reads a goal from a different episode.
#include <cstdint>
#include <vector>

#include "reach/nn/binary_io.h"
#include "reach/rl/nn_types.h"

namespace reach::rl {

struct TransitionDims {
  int obs = 0;
  int goal = 0;
  int action = 0;
  int pixels = 0;  // bytes of the camera frame that comes with an observation (0: none)
};

// One running episode, one column per step; grows (rarely) to the longest episode seen.
class EpisodeBuffer {
 public:
  explicit EpisodeBuffer(TransitionDims dims, int reserve_steps = 1);
  void clear() { length_ = 0; }
  // Columns of the step being appended; fill them, then call commit(...).
  void append(const ConstMatRef<Real>& obs, const ConstMatRef<Real>& achieved,
              const ConstMatRef<Real>& desired, const ConstMatRef<Real>& action, Real reward,
              const ConstMatRef<Real>& next_obs, const ConstMatRef<Real>& next_achieved,
              bool terminated, bool success, const std::uint8_t* pixels = nullptr);
  int length() const { return length_; }
  TransitionDims dims() const { return dims_; }

  MatR obs, achieved, desired, action, next_obs, next_achieved;
  VecR reward, terminated, success;
  std::vector<std::uint8_t> pixels;  // dims().pixels bytes per step: the observation's frame

 private:
  void grow(int steps);
  TransitionDims dims_;
  int length_ = 0;
};

class ReplayBuffer {
 public:
  ReplayBuffer(TransitionDims dims, int capacity);

  void addEpisode(const EpisodeBuffer& episode);
  // Uniform over valid stored transitions.
  template <typename RngT>
  int sampleIndex(RngT& rng) const {
    for (;;) {
      const int i = static_cast<int>(rng.below(static_cast<std::uint64_t>(size_)));
      if (ep_len_[i] > 0) return i;
    }
  }
  int size() const { return size_; }
  int capacity() const { return capacity_; }
  int validCount() const { return valid_count_; }
  TransitionDims dims() const { return dims_; }
  // Episode of slot i: its first slot and length (0 when invalidated); its steps are
  // (start + t) % capacity for t < length.
  int episodeStart(int i) const { return ep_start_[i]; }
  int episodeLength(int i) const { return ep_len_[i]; }
  int slot(int start, int t) const { return (start + t) % capacity_; }
  std::int64_t episodesAdded() const { return episodes_added_; }

  void save(nn::BinaryWriter& w) const;
  void load(nn::BinaryReader& r);

  MatR obs, achieved, desired, action, next_obs, next_achieved;
  VecR reward, terminated, success;
  std::vector<std::uint8_t> pixels;  // dims().pixels bytes per slot
  const std::uint8_t* pixelsAt(int slot) const {
    return pixels.data() + static_cast<std::size_t>(slot) * dims_.pixels;
  }

 private:
  void invalidateEpisodeAt(int i);
  void read(nn::BinaryReader& r);
  void checkLoaded(const nn::BinaryReader& r) const;
  TransitionDims dims_;
  int capacity_;
  int pos_ = 0, size_ = 0, valid_count_ = 0;
  std::int64_t episodes_added_ = 0;
  std::vector<std::int32_t> ep_start_, ep_len_;
};

}  // namespace reach::rl
