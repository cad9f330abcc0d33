#include "reach/vision/dataset.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "reach/common/atomic_file.h"
#include "reach/common/file_checks.h"
#include "reach/common/png.h"

namespace reach::vision {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kIndex = "index.csv";
constexpr const char* kMeta = "meta.json";
constexpr const char* kAppearance = "appearance.jsonl";
constexpr int kFormatVersion = 1;
constexpr const char* kHeader =
    "file,seed,target_x,target_y,target_z,axis_x,axis_y,axis_z,lying,arm_moved,"
    "q1,q2,q3,q4,q5,q6,visible_fraction";
constexpr int kColumns = 17;

json viewJson(const CameraView& v) {
  json rot = json::array();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) rot.push_back(v.world_from_camera.linear()(r, c));
  const Eigen::Vector3d t = v.world_from_camera.translation();
  return {{"width", v.width},
          {"height", v.height},
          {"fx", v.intrinsics.fx},
          {"fy", v.intrinsics.fy},
          {"cx", v.intrinsics.cx},
          {"cy", v.intrinsics.cy},
          {"position", {t.x(), t.y(), t.z()}},
          {"rotation", rot}};
}

// A JSON integer within [lo, hi]: get<int>() would truncate 1.5, wrap 4294967297 to 1, and a
// double beyond int's range is undefined behaviour.
long long integerIn(const json& j, const char* key, long long lo, long long hi) {
  const json& v = j.at(key);
  if (!v.is_number_integer()) throw std::runtime_error(std::string(key) + " must be an integer");
  const bool too_big = v.is_number_unsigned() && v.get<std::uint64_t>() > std::uint64_t(hi);
  const long long x = too_big ? hi : v.get<long long>();
  if (too_big || x < lo) {
    throw std::runtime_error(std::string(key) + " " + v.dump() + " is outside [" +
                             std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  return x;
}

// JSON has no NaN, but 1e999 parses as infinity.
double finiteNumber(const json& j, const char* key) {
  const json& v = j.at(key);
  if (!v.is_number()) throw std::runtime_error(std::string(key) + " must be a number");
  const double x = v.get<double>();
  if (!std::isfinite(x)) throw std::runtime_error(std::string(key) + " must be finite");
  return x;
}

double positiveNumber(const json& j, const char* key) {
  const double x = finiteNumber(j, key);
  if (!(x > 0))
    throw std::runtime_error(std::string(key) + " " + j.at(key).dump() + " must be > 0");
  return x;
}

std::string oneOf(const json& j, const char* key, std::initializer_list<const char*> values) {
  const auto s = j.at(key).get<std::string>();
  for (const char* v : values)
    if (s == v) return s;
  throw std::runtime_error(std::string(key) + " '" + s + "' is not one this build knows");
}

CameraView viewFrom(const json& j) {
  CameraView v;
  v.width = static_cast<int>(integerIn(j, "width", 1, 4096));
  v.height = static_cast<int>(integerIn(j, "height", 1, 4096));
  v.intrinsics = {finiteNumber(j, "fx"), finiteNumber(j, "fy"), finiteNumber(j, "cx"),
                  finiteNumber(j, "cy")};
  const auto& p = j.at("position");
  const auto& r = j.at("rotation");
  if (p.size() != 3 || r.size() != 9) throw std::runtime_error("camera position/rotation sizes");
  v.world_from_camera.translation() =
      Eigen::Vector3d(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
  for (int i = 0; i < 9; ++i) v.world_from_camera.linear()(i / 3, i % 3) = r[i].get<double>();
  v.validate();
  return v;
}

std::string row(const FrameLabel& l) {
  std::ostringstream s;
  s.precision(17);
  s << l.file << ',' << l.seed << ',' << l.target.x() << ',' << l.target.y() << ',' << l.target.z()
    << ',' << l.axis.x() << ',' << l.axis.y() << ',' << l.axis.z() << ',' << (l.lying ? 1 : 0)
    << ',' << (l.arm_moved ? 1 : 0);
  for (double q : l.q) s << ',' << q;
  s << ',' << l.visible_fraction << '\n';
  return s.str();
}

FrameLabel parseRow(const std::string& line, const std::string& where) {
  std::vector<std::string> cells;
  std::stringstream in(line);
  for (std::string cell; std::getline(in, cell, ',');) cells.push_back(cell);
  if (static_cast<int>(cells.size()) != kColumns) {
    throw std::runtime_error(where + ": " + std::to_string(cells.size()) + " columns, expected " +
                             std::to_string(kColumns));
  }
  const auto number = [&](int c) {
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(cells[c], &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != cells[c].size() || !std::isfinite(v)) {
      throw std::runtime_error(where + ": column " + std::to_string(c + 1) + " ('" + cells[c] +
                               "') is not a finite number");
    }
    return v;
  };
  FrameLabel l;
  l.file = cells[0];
  if (l.file.empty() || l.file.find("..") != std::string::npos || l.file.front() == '/') {
    throw std::runtime_error(where + ": frame file '" + l.file +
                             "' must be a path inside the data set");
  }
  try {
    std::size_t used = 0;
    l.seed = std::stoull(cells[1], &used);
    if (used != cells[1].size()) throw std::invalid_argument("trailing characters");
  } catch (const std::exception&) {
    throw std::runtime_error(where + ": seed '" + cells[1] + "' is not an unsigned integer");
  }
  const auto flag = [&](int c) {
    const double v = number(c);
    if (v != 0 && v != 1) {
      throw std::runtime_error(where + ": column " + std::to_string(c + 1) + " ('" + cells[c] +
                               "') must be 0 or 1");
    }
    return v == 1;
  };
  l.target = {number(2), number(3), number(4)};
  l.axis = {number(5), number(6), number(7)};
  if (!(std::abs(l.axis.norm() - 1.0) < 1e-6)) {
    throw std::runtime_error(where + ": the cylinder axis (columns 6-8) is not a unit vector");
  }
  l.lying = flag(8);
  l.arm_moved = flag(9);
  for (int j = 0; j < 6; ++j) l.q[j] = number(10 + j);
  l.visible_fraction = number(16);
  // -1: not measured (the recorder's mark for frames of a moving arm it could not compare).
  if (l.visible_fraction != -1 && !(l.visible_fraction >= 0 && l.visible_fraction <= 1)) {
    throw std::runtime_error(where + ": visible fraction " + cells[16] +
                             " is outside [0, 1] (or -1, not measured)");
  }
  return l;
}

void requireRegularFile(const fs::path& p, std::uintmax_t max_bytes = kNoSizeLimit) {
  if (const auto problem = fileProblem(p, max_bytes)) {
    throw std::runtime_error(p.string() + " is " + *problem);
  }
}

// meta.json is a few hundred bytes.
constexpr std::uintmax_t kMaxMetaBytes = 1 << 20;

std::string slurp(const fs::path& p) {
  requireRegularFile(p, kMaxMetaBytes);
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + p.string());
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// appearance.jsonl: line n belongs to frame n - 1.
void readAppearance(const fs::path& path, std::vector<FrameLabel>& labels) {
  requireRegularFile(path);
  std::ifstream in(path);
  std::string line;
  std::size_t n = 0;
  for (; std::getline(in, line); ++n) {
    const std::string where = path.string() + ":" + std::to_string(n + 1);
    if (n >= labels.size()) throw std::runtime_error(where + ": more lines than frames");
    try {
      const json j = json::parse(line);
      FrameLabel& l = labels[n];
      if (j.at("file").get<std::string>() != l.file)
        throw std::runtime_error("file " + j.at("file").dump() + " is not frame " + l.file);
      l.view = viewFrom(j.at("camera"));
      l.appearance = j.at("draw").dump();
      l.empty_file = j.value("empty", "");
      if (l.empty_file.find("..") != std::string::npos ||
          (!l.empty_file.empty() && l.empty_file.front() == '/'))
        throw std::runtime_error("empty file '" + l.empty_file + "' must be inside the data set");
    } catch (const std::exception& e) {
      throw std::runtime_error(where + ": " + e.what());
    }
  }
  if (n != labels.size())
    throw std::runtime_error(path.string() + ": " + std::to_string(n) + " lines for " +
                             std::to_string(labels.size()) + " frames");
}

}  // namespace

std::string frameFileName(std::size_t index) {
  char name[32];
  std::snprintf(name, sizeof name, "%06zu.png", index);
  return name;
}

Dataset Dataset::open(const std::string& dir) {
  Dataset d;
  d.dir_ = dir;
  const fs::path meta_path = fs::path(dir) / kMeta;
  const fs::path index_path = fs::path(dir) / kIndex;
  if (!fs::exists(meta_path) || !fs::exists(index_path)) {
    throw std::runtime_error(dir + " is not a data set (no " + std::string(kMeta) + " and " +
                             kIndex + "; record one with reach-vision dataset)");
  }
  try {
    const json meta = json::parse(slurp(meta_path));
    const long long format = integerIn(meta, "format", 0, std::numeric_limits<int>::max());
    if (format != kFormatVersion) {
      throw std::runtime_error("format " + std::to_string(format) + ", this build reads " +
                               std::to_string(kFormatVersion));
    }
    d.info_.view = viewFrom(meta.at("camera"));
    const json& g = meta.at("cylinder");
    d.info_.geometry = {positiveNumber(g, "radius"), positiveNumber(g, "length"),
                        finiteNumber(g, "table_z")};
    d.info_.arm = oneOf(meta, "arm", {"initial", "random"});
    d.info_.cylinder = oneOf(meta, "cylinder_body", {"ghost", "physical"});
    d.info_.on_side_fraction = finiteNumber(meta, "on_side_fraction");
    if (!(d.info_.on_side_fraction >= 0 && d.info_.on_side_fraction <= 1)) {
      throw std::runtime_error("on_side_fraction must be in [0, 1]");
    }
    if (!meta.at("seed").is_number_unsigned()) {
      throw std::runtime_error("seed must be an unsigned integer");
    }
    d.info_.seed = meta.at("seed").get<std::uint64_t>();
    d.info_.server_version = meta.value("server_version", "");
    d.info_.appearance = meta.value("appearance", "none");
    d.info_.camera_hidden = meta.value("camera_hidden", false);
  } catch (const std::exception& e) {
    throw std::runtime_error(meta_path.string() + ": " + e.what());
  }
  requireRegularFile(index_path);
  std::ifstream in(index_path);
  std::string line;
  if (!std::getline(in, line) || line != kHeader) {
    throw std::runtime_error(index_path.string() + ":1: not the expected header (" + kHeader + ")");
  }
  for (int n = 2; std::getline(in, line); ++n) {
    if (line.empty()) continue;
    d.labels_.push_back(parseRow(line, index_path.string() + ":" + std::to_string(n)));
  }
  if (const fs::path a = fs::path(dir) / kAppearance; fs::exists(a)) readAppearance(a, d.labels_);
  return d;
}

Frame Dataset::loadFrame(const std::string& path) const { return loadFrame(path, info_.view); }

Frame Dataset::loadFrame(const std::string& path, const CameraView& view) const {
  png::RgbImage image;
  try {
    image = png::readFile(path);
  } catch (const std::exception& e) {
    throw std::runtime_error(e.what());
  }
  if (image.width != view.width || image.height != view.height) {
    throw std::runtime_error(path + ": " + std::to_string(image.width) + "x" +
                             std::to_string(image.height) + " pixels, the camera has " +
                             std::to_string(view.width) + "x" + std::to_string(view.height));
  }
  return {view, std::move(image.rgb)};
}

Frame Dataset::frame(std::size_t i) const {
  const FrameLabel& l = labels_.at(i);
  return loadFrame((fs::path(dir_) / l.file).string(), l.view ? *l.view : info_.view);
}

std::optional<Frame> Dataset::emptyFrame(std::size_t i) const {
  const FrameLabel& l = labels_.at(i);
  if (l.empty_file.empty()) return std::nullopt;
  return loadFrame((fs::path(dir_) / l.empty_file).string(), l.view ? *l.view : info_.view);
}

std::vector<std::string> Dataset::backgroundFiles() const {
  std::vector<std::string> out;
  const fs::path bg = fs::path(dir_) / "background";
  if (!fs::is_directory(bg)) return out;
  for (const auto& e : fs::directory_iterator(bg)) {
    if (e.path().extension() == ".png") out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

DatasetWriter::DatasetWriter(std::string dir, DatasetInfo info)
    : dir_(std::move(dir)), info_(std::move(info)) {
  if (fs::exists(fs::path(dir_) / kIndex) || fs::exists(fs::path(dir_) / kMeta)) {
    throw std::runtime_error(dir_ + " already holds a data set; choose another folder");
  }
  fs::create_directories(fs::path(dir_) / "frames");
}

void DatasetWriter::addFrame(std::size_t index, FrameLabel label, const std::string& png,
                             const std::string& empty_png) {
  label.file = "frames/" + frameFileName(index);
  writeFileAtomically(fs::path(dir_) / label.file, png, /*durable=*/false);
  if (!empty_png.empty()) {
    label.empty_file = "empty/" + frameFileName(index);
    fs::create_directories(fs::path(dir_) / "empty");
    writeFileAtomically(fs::path(dir_) / label.empty_file, empty_png, /*durable=*/false);
  }
  std::lock_guard lock(mu_);
  if (labels_.size() <= index) {
    labels_.resize(index + 1);
    present_.resize(index + 1, 0);
  }
  labels_[index] = std::move(label);
  present_[index] = 1;
}

void DatasetWriter::addBackground(std::size_t index, const std::string& png) {
  writeFileAtomically(fs::path(dir_) / "background" / frameFileName(index), png, false);
  std::lock_guard lock(mu_);
  ++backgrounds_;
}

void DatasetWriter::finish() {
  std::lock_guard lock(mu_);
  std::string index = std::string(kHeader) + "\n";
  for (std::size_t i = 0; i < labels_.size(); ++i) {
    if (!present_[i]) throw std::logic_error("data set frame " + std::to_string(i) + " missing");
    index += row(labels_[i]);
  }
  std::string draws;
  bool any_draw = false;
  for (const FrameLabel& l : labels_) {
    json line = {{"file", l.file},
                 {"camera", viewJson(l.view ? *l.view : info_.view)},
                 {"draw", l.appearance.empty() ? json::object() : json::parse(l.appearance)}};
    if (!l.empty_file.empty()) line["empty"] = l.empty_file;
    any_draw |= l.view.has_value() || !l.appearance.empty() || !l.empty_file.empty();
    draws += line.dump() + "\n";
  }
  if (any_draw) writeFileAtomically(fs::path(dir_) / kAppearance, draws);
  const CylinderGeometry& g = info_.geometry;
  json meta = {{"format", kFormatVersion},
               {"camera", viewJson(info_.view)},
               {"cylinder", {{"radius", g.radius}, {"length", g.length}, {"table_z", g.table_z}}},
               {"arm", info_.arm},
               {"cylinder_body", info_.cylinder},
               {"on_side_fraction", info_.on_side_fraction},
               {"seed", info_.seed},
               {"frames", labels_.size()},
               {"background_frames", backgrounds_},
               {"server_version", info_.server_version}};
  if (info_.appearance != "none") {
    meta["appearance"] = info_.appearance;
    meta["camera_hidden"] = info_.camera_hidden;
  }
  writeFileAtomically(fs::path(dir_) / kIndex, index);
  writeFileAtomically(fs::path(dir_) / kMeta, meta.dump(2) + "\n");
}

}  // namespace reach::vision
