#pragma once
// Multi-layer perceptron built from Dense layers with explicit forward/backward into buffers
// preallocated for a maximum batch. Callers write inputs straight into input() (e.g. a critic
// writes obs in the top rows and the action in the bottom rows) so concatenation costs nothing,
// and read d(loss)/d(input) from inputGrad(), which is what actor updates need from a critic.
#include <optional>
#include <span>
#include <stdexcept>
#include <vector>

#include "reach/common/rng.h"
#include "reach/nn/activation.h"
#include "reach/nn/binary_io.h"
#include "reach/nn/dense.h"
#include "reach/nn/param_view.h"
#include "reach/nn/tensor.h"

namespace reach::nn {

// {in, hidden..., out}, the widths argument of Mlp.
inline std::vector<int> mlpWidths(int in, const std::vector<int>& hidden, int out) {
  std::vector<int> w{in};
  w.insert(w.end(), hidden.begin(), hidden.end());
  w.push_back(out);
  return w;
}

template <typename T>
class Mlp {
 public:
  Mlp() = default;
  // widths = {in, hidden..., out}.
  Mlp(std::vector<int> widths, Activation hidden, Activation output, int max_batch)
      : widths_(std::move(widths)), hidden_(hidden), output_(output), max_batch_(max_batch) {
    if (widths_.size() < 2) throw std::invalid_argument("Mlp needs at least in and out widths");
    const int n = static_cast<int>(widths_.size()) - 1;
    layers_.resize(n);
    acts_.resize(n);
    grads_.resize(n);
    for (int l = 0; l < n; ++l) {
      layers_[l].resize(widths_[l], widths_[l + 1]);
      acts_[l] = Mat<T>::Zero(widths_[l + 1], max_batch);
      grads_[l] = Mat<T>::Zero(widths_[l + 1], max_batch);
    }
    x_ = Mat<T>::Zero(widths_.front(), max_batch);
    dx_ = Mat<T>::Zero(widths_.front(), max_batch);
  }

  // He for ReLU hidden layers, Xavier otherwise; optionally a small uniform output layer.
  void init(Rng& rng, bool small_output = false) {
    for (int l = 0; l < numLayers(); ++l) {
      const bool last = l + 1 == numLayers();
      Init kind = activationOf(l) == Activation::kRelu ? Init::kHe : Init::kXavier;
      if (last && small_output) kind = Init::kUniformSmall;
      layers_[l].init(kind, rng);
    }
  }

  int inputSize() const { return widths_.front(); }
  int outputSize() const { return widths_.back(); }
  int maxBatch() const { return max_batch_; }
  int numLayers() const { return static_cast<int>(layers_.size()); }
  const std::vector<int>& widths() const { return widths_; }
  Dense<T>& layer(int l) { return layers_[l]; }
  const Dense<T>& layer(int l) const { return layers_[l]; }

  auto input(int batch) { return x_.leftCols(checked(batch)); }
  auto output(int batch) const { return acts_.back().leftCols(batch); }
  // Upstream gradient d(loss)/d(output); fill it, then call backward().
  auto gradOutput(int batch) { return grads_.back().leftCols(checked(batch)); }
  auto inputGrad(int batch) const { return dx_.leftCols(batch); }

  void forward(int batch) {
    checked(batch);
    for (int l = 0; l < numLayers(); ++l) {
      auto y = acts_[l].leftCols(batch);
      const Activation act = activationOf(l);
      const bool relu = act == Activation::kRelu;
      if (l == 0) {
        layers_[l].forward(x_.leftCols(batch), y, relu);
      } else {
        layers_[l].forward(acts_[l - 1].leftCols(batch), y, relu);
      }
      if (!relu) activate<T>(act, y);
    }
  }
  void forward(const ConstMatRef<T>& x) {
    const int batch = static_cast<int>(x.cols());
    input(batch) = x;
    forward(batch);
  }

  // Backpropagates gradOutput() (consumed in place). param_grads=false leaves dW/db alone
  // (a frozen critic in an actor update); input_grad=false skips the first layer's dX.
  void backward(int batch, bool param_grads = true, bool input_grad = false) {
    // Set when the layer above already applied this layer's ReLU derivative to grads_[l].
    bool derivative_applied = false;
    for (int l = numLayers() - 1; l >= 0; --l) {
      auto dy = grads_[l].leftCols(batch);
      if (!derivative_applied) activateBackward<T>(activationOf(l), acts_[l].leftCols(batch), dy);
      const bool first = l == 0;
      if (first && !input_grad) {
        if (param_grads) layers_[l].backward(x_.leftCols(batch), dy, nullptr);
        break;
      }
      MatRef<T> dx = first ? dx_.leftCols(batch) : grads_[l - 1].leftCols(batch);
      derivative_applied = !first && activationOf(l - 1) == Activation::kRelu;
      std::optional<ConstMatRef<T>> below;
      if (derivative_applied) below.emplace(acts_[l - 1].leftCols(batch));
      const ConstMatRef<T>* relu_below = below ? &*below : nullptr;
      if (param_grads) {
        auto x = first ? x_.leftCols(batch) : acts_[l - 1].leftCols(batch);
        layers_[l].backward(x, dy, &dx, relu_below);
      } else {
        layers_[l].backwardInput(dy, dx, relu_below);
      }
    }
  }

  void zeroGrad() {
    for (auto& layer : layers_) layer.zeroGrad();
  }
  std::vector<ParamView<T>> params() {
    std::vector<ParamView<T>> p;
    for (auto& layer : layers_) {
      p.push_back({layer.W.data(), layer.dW.data(), layer.W.size()});
      p.push_back({layer.b.data(), layer.db.data(), layer.b.size()});
    }
    return p;
  }
  Eigen::Index numParams() const {
    Eigen::Index n = 0;
    for (const auto& layer : layers_) n += layer.W.size() + layer.b.size();
    return n;
  }

  void copyParamsFrom(const Mlp& other) {
    for (int l = 0; l < numLayers(); ++l) {
      layers_[l].W = other.layers_[l].W;
      layers_[l].b = other.layers_[l].b;
    }
  }
  // this = tau * source + (1 - tau) * this (target networks).
  void polyakFrom(const Mlp& source, T tau) {
    for (int l = 0; l < numLayers(); ++l) {
      layers_[l].W = tau * source.layers_[l].W + (T(1) - tau) * layers_[l].W;
      layers_[l].b = tau * source.layers_[l].b + (T(1) - tau) * layers_[l].b;
    }
  }

  void save(BinaryWriter& w) const {
    w.tag("mlp");
    w.pod(static_cast<std::int32_t>(widths_.size()));
    for (int width : widths_) w.pod(static_cast<std::int32_t>(width));
    for (const auto& layer : layers_) {
      w.matrix(layer.W);
      w.vector(layer.b);
    }
  }
  void load(BinaryReader& r) {
    r.expectTag("mlp");
    const auto n = r.pod<std::int32_t>();
    if (n != static_cast<std::int32_t>(widths_.size())) {
      throw std::runtime_error("checkpoint: network depth differs");
    }
    for (int width : widths_) {
      if (r.pod<std::int32_t>() != width) throw std::runtime_error("checkpoint: width differs");
    }
    for (auto& layer : layers_) {
      r.matrix(layer.W);
      r.vector(layer.b);
    }
  }

 private:
  Activation activationOf(int l) const { return l + 1 == numLayers() ? output_ : hidden_; }
  int checked(int batch) const {
    if (batch < 1 || batch > max_batch_) throw std::out_of_range("Mlp: batch exceeds max_batch");
    return batch;
  }

  std::vector<int> widths_;
  Activation hidden_ = Activation::kRelu;
  Activation output_ = Activation::kIdentity;
  int max_batch_ = 0;
  std::vector<Dense<T>> layers_;
  std::vector<Mat<T>> acts_;   // post-activation outputs per layer
  std::vector<Mat<T>> grads_;  // d(loss)/d(output of layer l), reused in place
  Mat<T> x_, dx_;
};

extern template class Mlp<float>;
extern template class Mlp<double>;

}  // namespace reach::nn
