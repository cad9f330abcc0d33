// Values read back from archives are range-checked before use: a file that lies (NaN weights,
// a negative optimiser step, a folder where a file should be) is refused with what is wrong,
// never loaded into a network that then computes NaN.
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>

#include "archive_file_checks.h"
#include "reach/nn/adam.h"
#include "reach/nn/mlp.h"
#include "reach/nn/spatial_softargmax.h"
#include "temp_path.h"

namespace reach::nn {
namespace {

using reach::test::expectRefused;

TEST(FileValues, NonFiniteWeightIsRefusedNamingTheSection) {
  Rng rng(3);
  Mlp<float> a({3, 4, 2}, Activation::kRelu, Activation::kIdentity, 1);
  a.init(rng);
  for (float bad :
       {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
    Mlp<float> lying = a;
    lying.layer(1).W(1, 2) = bad;
    BinaryWriter w;
    lying.save(w);
    Mlp<float> b({3, 4, 2}, Activation::kRelu, Activation::kIdentity, 1);
    BinaryReader r(w.bytes());
    expectRefused([&] { b.load(r); }, "section 'mlp': a 2x4 matrix holds a non-finite value");
    BinaryReader r2(w.bytes());
    expectRefused([&] { b.load(r2); }, "row 1, column 2");
  }
}

std::string adamBytes(std::int64_t step, double m, double v) {
  BinaryWriter w;
  w.tag("adam");
  w.pod(step);
  w.vector(Vec<double>::Constant(2, m).eval());
  w.vector(Vec<double>::Constant(2, v).eval());
  return w.bytes();
}

TEST(FileValues, AdamStepAndMomentsAreRangeChecked) {
  Vec<double> x = Vec<double>::Zero(2), g = Vec<double>::Zero(2);
  Adam<double> adam({{x.data(), g.data(), 2}}, {});
  const auto load = [&](const std::string& bytes) {
    return [&adam, bytes] {
      BinaryReader r(bytes);
      adam.load(r);
    };
  };
  load(adamBytes(5, 0.1, 0.2))();
  EXPECT_EQ(adam.steps(), 5);
  expectRefused(load(adamBytes(-1, 0.1, 0.2)), "section 'adam': step count -1 out of range");
  expectRefused(load(adamBytes(std::numeric_limits<std::int64_t>::max(), 0.1, 0.2)),
                "out of range");
  expectRefused(load(adamBytes(5, 0.1, -0.2)), "second moment is negative");
  expectRefused(load(adamBytes(5, std::numeric_limits<double>::quiet_NaN(), 0.2)), "non-finite");
}

// beta = exp(log beta): above e^88.7 a float is infinite and the soft-argmax NaN.
TEST(FileValues, SoftArgmaxTemperatureMustGiveAFiniteBeta) {
  SoftArgmaxOptions learnt;
  learnt.learn_temperature = true;
  SpatialSoftArgmax<float> a(2, 3, 3, 1, learnt);
  a.log_beta(1) = 81.0f;
  BinaryWriter w;
  a.save(w);
  SpatialSoftArgmax<float> b(2, 3, 3, 1, learnt);
  BinaryReader r(w.bytes());
  expectRefused([&] { b.load(r); },
                "section 'spatial_softargmax': a log inverse temperature above 80");
  a.log_beta(1) = 80.0f;
  BinaryWriter ok;
  a.save(ok);
  BinaryReader r2(ok.bytes());
  EXPECT_NO_THROW(b.load(r2));
}

TEST(FileValues, LoadBytesRefusesAFolder) {
  const std::string dir = test::tempPath("folder");
  std::filesystem::create_directories(dir);
  expectRefused([&] { loadBytes(dir); }, "is not a regular file");
  std::filesystem::remove_all(dir);
  expectRefused([&] { loadBytes(dir); }, "cannot open");
}

}  // namespace
}  // namespace reach::nn
