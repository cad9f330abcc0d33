#pragma once
// Little binary archive for checkpoints: tagged, length-checked records appended to a string
// (written atomically by the caller) and read back with shape checks, so a checkpoint from a
// different network layout fails loudly instead of loading garbage.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>

#include "reach/nn/tensor.h"

namespace reach::nn {

class BinaryWriter {
 public:
  template <typename T>
  requires std::is_trivially_copyable_v<T>
  void pod(const T& v) { bytes_.append(reinterpret_cast<const char*>(&v), sizeof(T)); }
  void tag(std::string_view t) {
    pod(static_cast<std::uint32_t>(t.size()));
    bytes_.append(t);
  }
  template <typename T>
  void matrix(const Mat<T>& m) {
    pod(static_cast<std::int64_t>(m.rows()));
    pod(static_cast<std::int64_t>(m.cols()));
    pod(static_cast<std::uint32_t>(sizeof(T)));
    bytes_.append(reinterpret_cast<const char*>(m.data()), sizeof(T) * m.size());
  }
  template <typename T>
  void vector(const Vec<T>& v) {
    Mat<T> m = v;
    matrix(m);
  }
  // n raw bytes (the caller records how many).
  void raw(const std::uint8_t* data, std::size_t n) {
    bytes_.append(reinterpret_cast<const char*>(data), n);
  }
  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

class BinaryReader {
 public:
  explicit BinaryReader(std::string bytes) : bytes_(std::move(bytes)) {}

  template <typename T>
  requires std::is_trivially_copyable_v<T> T pod() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  void expectTag(std::string_view t) {
    const auto n = pod<std::uint32_t>();
    need(n);
    if (std::string_view(bytes_.data() + pos_, n) != t) {
      throw std::runtime_error("checkpoint: expected section '" + std::string(t) + "', found '" +
                               std::string(bytes_.data() + pos_, n) + "'");
    }
    section_pos_ = pos_;
    section_len_ = n;
    pos_ += n;
  }
  // Reads into m, which must already have the saved shape.
  template <typename T>
  void matrix(Mat<T>& m) {
    const auto rows = pod<std::int64_t>();
    const auto cols = pod<std::int64_t>();
    const auto size = pod<std::uint32_t>();
    if (rows != m.rows() || cols != m.cols() || size != sizeof(T)) {
      throw std::runtime_error("checkpoint: matrix shape " + std::to_string(rows) + "x" +
                               std::to_string(cols) + " does not match " +
                               std::to_string(m.rows()) + "x" + std::to_string(m.cols()));
    }
    need(sizeof(T) * m.size());
    std::memcpy(m.data(), bytes_.data() + pos_, sizeof(T) * m.size());
    pos_ += sizeof(T) * m.size();
    if constexpr (std::is_floating_point_v<T>) requireFinite(m);
  }
  template <typename T>
  void vector(Vec<T>& v) {
    Mat<T> m(v.size(), 1);
    matrix(m);
    v = m;
  }
  void raw(std::uint8_t* data, std::size_t n) {
    need(n);
    std::memcpy(data, bytes_.data() + pos_, n);
    pos_ += n;
  }
  bool atEnd() const { return pos_ == bytes_.size(); }
  // Bytes not yet read: what a size read from the file is checked against before anything of
  // that size is allocated.
  std::size_t remaining() const { return bytes_.size() - pos_; }
  // The last section tag read, for messages ("" before the first).
  std::string_view section() const {
    return std::string_view(bytes_.data() + section_pos_, section_len_);
  }
  // Throws "checkpoint: section 'S': what" (the owner's range checks, named like the reader's).
  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error("checkpoint: section '" + std::string(section()) + "': " + what);
  }

 private:
  // Weights, moments and stored transitions are finite in every file this code writes; a NaN
  // would spread through every later update without an error.
  template <typename T>
  void requireFinite(const Mat<T>& m) const {
    if (m.allFinite()) return;
    Eigen::Index i = 0;
    while (std::isfinite(m.data()[i])) ++i;
    fail("a " + std::to_string(m.rows()) + "x" + std::to_string(m.cols()) +
         " matrix holds a non-finite value (" + std::to_string(m.data()[i]) + " at row " +
         std::to_string(i % m.rows()) + ", column " + std::to_string(i / m.rows()) + ")");
  }
  void need(std::size_t n) const {
    // Written so that a huge n read from a damaged file cannot wrap around.
    if (n > bytes_.size() - pos_) throw std::runtime_error("checkpoint: truncated");
  }
  std::string bytes_;
  std::size_t pos_ = 0;
  // Offsets, not a view: a moved reader's short string moves its characters.
  std::size_t section_pos_ = 0, section_len_ = 0;
};

// Whole-file helpers (atomic write, throwing read).
void saveBytes(const std::string& path, const std::string& bytes);
std::string loadBytes(const std::string& path);

}  // namespace reach::nn
