#pragma once
// The network library's matrix vocabulary, which nearly every RL signature speaks, as names of
// reach::rl. The only such using-declarations: everything else of reach_nn (Mlp, Adam, the
// archive, ...) is spelled nn:: where it is used.
#include "reach/nn/tensor.h"

namespace reach::rl {

using nn::ConstMatRef;
using nn::Mat;
using nn::MatR;
using nn::MatRef;
using nn::Real;
using nn::Vec;
using nn::VecR;

}  // namespace reach::rl
