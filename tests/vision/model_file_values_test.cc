// Sizes read from vision files are checked before they allocate or index: a model file of a few
// dozen bytes (with a good checksum: FNV guards against damage, not lies) that describes a
// network of gigabytes, and data set metadata or labels out of their range, are refused with
// what is wrong instead of allocating, truncating or loading garbage.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "archive_file_checks.h"
#include "reach/common/checksum.h"
#include "reach/common/png.h"
#include "reach/nn/archive_file.h"
#include "reach/vision/cnn_extractor.h"
#include "reach/vision/dataset.h"
#include "reach/vision/feature_point_autoencoder.h"

namespace reach::vision {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("reach_values_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

using reach::test::expectRefused;

// A CNN model file holding only the sizes of its one network (no weights follow).
std::string cnnFileClaiming(const fs::path& dir, const CnnConfig& c) {
  const std::string path = (dir / "cnn.bin").string();
  nn::saveArchiveFile(path, {"CNN model", "reach-cnn-extractor", 2}, [&](nn::BinaryWriter& w) {
    w.pod(std::int32_t{1});
    writeCnnConfig(w, c);
  });
  return path;
}

TEST(VisionModelFiles, CnnSizesThatWouldAllocateTooMuchAreRefused) {
  const fs::path dir = scratch("cnn");
  CnnConfig big;  // 8x8 frames, two 1024-channel layers: 9.4 M weights in a 100-byte file
  big.width = big.height = 8;
  big.channels = {1024, 1024};
  big.strides = {1, 1};
  expectRefused([&] { loadCnnModel(cnnFileClaiming(dir, big)); }, "weights, more than the");
  CnnConfig wide;  // 4096 x 4096 frames at stride 1: 84 M activations for a frame
  wide.width = wide.height = 4096;
  wide.channels = {2};
  wide.strides = {1};
  expectRefused([&] { loadCnnModel(cnnFileClaiming(dir, wide)); },
                "activations per frame, over the limit");
  CnnConfig nan_z;
  nan_z.z_scale = std::numeric_limits<double>::quiet_NaN();
  const std::string path = cnnFileClaiming(dir, nan_z);
  expectRefused([&] { loadCnnModel(path); }, "CNN model " + path + ": height readout");
  fs::remove_all(dir);
}

std::string autoencoderFileClaiming(const fs::path& dir, const AutoencoderConfig& c) {
  const std::string path = (dir / "ae.bin").string();
  nn::saveArchiveFile(path, {"autoencoder model", "reach-feature-point-autoencoder", 2},
                      [&](nn::BinaryWriter& w) {
                        for (int v : {c.width, c.height, c.channels1, c.channels2, c.points,
                                      c.decoder_hidden, c.downsample}) {
                          w.pod(static_cast<std::int32_t>(v));
                        }
                      });
  return path;
}

TEST(VisionModelFiles, AutoencoderSizesThatWouldAllocateTooMuchAreRefused) {
  const fs::path dir = scratch("ae");
  AutoencoderConfig deep;  // a decoder onto 512 x 512 x 3 values: 12.6 M weights
  deep.width = deep.height = 512;
  deep.downsample = 1;
  deep.decoder_hidden = 16;
  expectRefused([&] { loadAutoencoderModel(autoencoderFileClaiming(dir, deep), 1); },
                "weights, more than the");
  AutoencoderConfig wide;  // 4096 x 4096 frames: 150 M activations for a frame
  wide.width = wide.height = 4096;
  wide.channels1 = wide.channels2 = wide.points = 8;
  wide.downsample = 64;
  wide.decoder_hidden = 1;
  expectRefused([&] { loadAutoencoderModel(autoencoderFileClaiming(dir, wide), 1); },
                "activations per frame, over the limit");
  AutoencoderConfig negative;
  negative.channels2 = -4;
  expectRefused([&] { loadAutoencoderModel(autoencoderFileClaiming(dir, negative), 1); },
                "a layer size out of range");
  fs::remove_all(dir);
}

// A model file with bytes after its networks (a good checksum over them): another layout,
// or a file written over the end of another.
TEST(VisionModelFiles, TrailingBytesAreRefused) {
  const fs::path dir = scratch("trailing");
  const auto withTrailer = [](const std::string& path) {
    std::string body = nn::loadBytes(path);
    body.resize(body.size() - 8);
    body += "extra";
    const std::uint64_t sum = fnv1a64(body);
    body.append(reinterpret_cast<const char*>(&sum), sizeof sum);
    nn::saveBytes(path, body);
  };
  CnnConfig small;
  small.width = small.height = 16;
  small.channels = {2};
  small.strides = {2};
  CnnLocator cnn(small, 1);
  const std::string cnn_path = (dir / "cnn.bin").string();
  saveCnnModel(cnn_path, cnn);
  EXPECT_NO_THROW(loadCnnModel(cnn_path));
  withTrailer(cnn_path);
  expectRefused([&] { loadCnnModel(cnn_path); }, "trailing bytes after the networks");
  AutoencoderConfig ac;
  ac.width = ac.height = 12;
  ac.channels1 = ac.channels2 = 2;
  ac.points = 2;
  ac.decoder_hidden = 4;
  ac.downsample = 2;
  FeaturePointAutoencoder ae(ac, 1);
  const std::string ae_path = (dir / "ae.bin").string();
  saveAutoencoderModel(ae_path, ae);
  EXPECT_NO_THROW(loadAutoencoderModel(ae_path, 1));
  withTrailer(ae_path);
  expectRefused([&] { loadAutoencoderModel(ae_path, 1); }, "trailing bytes after the network");
  fs::remove_all(dir);
}

// A data set of one frame whose meta.json or index row the test then edits.
fs::path smallDataset() {
  const fs::path dir = scratch("dataset");
  fs::remove_all(dir);
  DatasetInfo info;
  info.view = viewOf(CameraParams{});
  DatasetWriter w(dir.string(), info);
  FrameLabel l;
  l.q = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
  l.visible_fraction = -1;  // not measured: loads
  w.addFrame(0, l,
             png::encode(120, 120, std::vector<std::uint8_t>(120 * 120 * 3).data(), 120 * 120 * 3));
  w.finish();
  return dir;
}

void editMeta(const fs::path& dir, const std::function<void(nlohmann::json&)>& edit) {
  std::ifstream in(dir / "meta.json");
  nlohmann::json meta = nlohmann::json::parse(in);
  edit(meta);
  std::ofstream(dir / "meta.json") << meta.dump();
}

TEST(VisionDatasetFiles, MetadataOutOfRangeIsRefusedNamingTheKey) {
  using nlohmann::json;
  const std::vector<std::pair<std::function<void(json&)>, std::string>> lies{
      {[](json& m) { m["camera"]["width"] = 120.5; }, "width must be an integer"},
      {[](json& m) { m["camera"]["width"] = 4294967416ull; }, "width 4294967416 is outside"},
      {[](json& m) { m["camera"]["height"] = -120; }, "height -120 is outside [1, 4096]"},
      {[](json& m) { m["format"] = 1e30; }, "format must be an integer"},
      {[](json& m) { m["cylinder"]["radius"] = -0.02; }, "radius -0.02 must be > 0"},
      {[](json& m) { m["cylinder"]["length"] = "long"; }, "length must be a number"},
      {[](json& m) { m["on_side_fraction"] = 2; }, "on_side_fraction must be in [0, 1]"},
      {[](json& m) { m["seed"] = -1; }, "seed must be an unsigned integer"},
      {[](json& m) { m["arm"] = "sideways"; }, "arm 'sideways' is not one this build knows"},
  };
  for (const auto& [edit, words] : lies) {
    const fs::path dir = smallDataset();
    EXPECT_NO_THROW(Dataset::open(dir.string()));
    editMeta(dir, edit);
    expectRefused([&] { Dataset::open(dir.string()); }, "meta.json: " + words);
    fs::remove_all(dir);
  }
}

TEST(VisionDatasetFiles, LabelsOutOfRangeAreRefusedNamingTheLine) {
  // The row: file, seed, target (3), axis (3), lying, arm moved, q (6), visible fraction.
  const std::string good = "frames/000000.png,0,0,0,0,0,0,1,0,0,0.1,0.2,0.3,0.4,0.5,0.6,";
  const std::vector<std::pair<std::string, std::string>> lies{
      {"frames/000000.png,0,0,0,0,0,0,1,2,0,0.1,0.2,0.3,0.4,0.5,0.6,1", "column 9 ('2')"},
      {"frames/000000.png,0,0,0,0,0,0,1,0,0.5,0.1,0.2,0.3,0.4,0.5,0.6,1",
       "column 10 ('0.5') must be 0 or 1"},
      {"frames/000000.png,0,0,0,0,0,0,3,0,0,0.1,0.2,0.3,0.4,0.5,0.6,1",
       "the cylinder axis (columns 6-8) is not a unit vector"},
      {good + "1.5", "visible fraction 1.5 is outside [0, 1]"},
      {good + "-0.5", "visible fraction -0.5"},
  };
  for (const auto& [row, words] : lies) {
    const fs::path dir = smallDataset();
    std::string index;
    {
      std::ifstream in(dir / "index.csv");
      std::getline(in, index);
    }
    std::ofstream(dir / "index.csv") << index << "\n" << row << "\n";
    expectRefused([&] { Dataset::open(dir.string()); }, "index.csv:2: " + words);
    fs::remove_all(dir);
  }
}

TEST(VisionDatasetFiles, PartsThatAreNotRegularFilesAreRefused) {
  const fs::path dir = smallDataset();
  fs::remove(dir / "index.csv");
  fs::create_directories(dir / "index.csv");
  expectRefused([&] { Dataset::open(dir.string()); }, "index.csv is not a regular file");
  fs::remove(dir / "meta.json");
  fs::create_directories(dir / "meta.json");
  expectRefused([&] { Dataset::open(dir.string()); }, "meta.json is not a regular file");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace reach::vision
