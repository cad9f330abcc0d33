#pragma once
// The vision networks' training loop: shuffled mini-batches for some epochs, each batch cut
// among threads that each own a replica of the network (gradients summed into replica 0,
// one Adam step, parameters copied back), and a cosine-decayed learning rate. The shuffle
// draws from the caller's RNG: a seed and a thread count give the same run (float sums
// depend on how a batch is split).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <thread>
#include <vector>

#include "reach/common/rng.h"
#include "reach/nn/adam.h"

namespace reach::vision {

struct DataParallelSchedule {
  int epochs = 1;
  int batch = 32;
  double learning_rate = 1e-3;
  double final_learning_rate = 1e-5;
};

// Samples per replica when a batch is cut among (at most batch) threads.
inline int samplesPerThread(int batch, int threads) {
  threads = std::min(threads, batch);
  return (batch + threads - 1) / threads;
}

// One replica per thread (at most batch), each for samplesPerThread() samples, all with the
// parameters that replica 0 draws from rng.
template <typename Net, typename Config>
std::vector<Net> makeReplicas(const Config& config, int batch, int threads, Rng& rng) {
  const int n = std::min(threads, batch), per_thread = samplesPerThread(batch, threads);
  std::vector<Net> replicas;
  replicas.reserve(n);
  for (int t = 0; t < n; ++t) replicas.emplace_back(config, per_thread);
  replicas[0].init(rng);
  for (int t = 1; t < n; ++t) replicas[t].copyParamsFrom(replicas[0]);
  return replicas;
}

// loss(net, samples, n, full_batch) computes net's gradients (already zeroed) on the n
// sample indices at samples, scaled by 1 / full_batch, and returns a Losses (summable with
// +=); epoch_end(epoch, sum of the epoch's Losses) follows every epoch.
template <typename Losses, typename Net, typename LossFn, typename EpochFn>
void trainDataParallel(std::vector<Net>& replicas, nn::Adam<float>& adam, std::size_t samples,
                       const DataParallelSchedule& s, Rng& rng, LossFn loss, EpochFn epoch_end) {
  const int threads = static_cast<int>(replicas.size());
  const int per_thread = (s.batch + threads - 1) / threads;
  std::vector<Losses> losses(threads);
  std::vector<std::size_t> order(samples);
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  const std::size_t steps_per_epoch = (samples + s.batch - 1) / s.batch;
  const double total_steps = static_cast<double>(steps_per_epoch) * s.epochs;
  std::size_t step = 0;
  for (int epoch = 1; epoch <= s.epochs; ++epoch) {
    for (std::size_t i = order.size(); i > 1; --i) {
      std::swap(order[i - 1], order[static_cast<std::size_t>(rng.next() % i)]);
    }
    Losses sum{};
    for (std::size_t first = 0; first < order.size(); first += s.batch, ++step) {
      const int batch = static_cast<int>(std::min<std::size_t>(s.batch, order.size() - first));
      const double share = static_cast<double>(step) / total_steps;
      adam.setLearningRate(s.final_learning_rate + 0.5 * (s.learning_rate - s.final_learning_rate) *
                                                       (1 + std::cos(std::numbers::pi * share)));
      const auto work = [&](int t) {
        const int begin = t * per_thread;
        const int n = std::max(0, std::min(per_thread, batch - begin));
        replicas[t].zeroGrad();
        losses[t] = n > 0 ? loss(replicas[t], order.data() + first + begin, n, batch) : Losses{};
      };
      std::vector<std::thread> pool;
      for (int t = 1; t < threads; ++t) pool.emplace_back(work, t);
      work(0);
      for (auto& th : pool) th.join();
      for (int t = 1; t < threads; ++t) replicas[0].addGradsFrom(replicas[t]);
      adam.step();
      for (int t = 1; t < threads; ++t) replicas[t].copyParamsFrom(replicas[0]);
      for (const Losses& l : losses) sum += l;
    }
    epoch_end(epoch, sum);
  }
}

}  // namespace reach::vision
