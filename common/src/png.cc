#include "reach/common/png.h"

#include <png.h>

#include <csetjmp>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>

#include "reach/common/atomic_file.h"
#include "reach/common/file_checks.h"

namespace reach::png {
namespace {

// What a decode may allocate: 2^24 pixels (48 MiB of RGB) is the largest frame a reach-server
// sends (rpc::kMaxFrameSide squared), and a few kB of zeros can claim 16384 x 16384 (768 MiB).
constexpr png_uint_32 kMaxSide = 16384;
constexpr std::uint64_t kMaxPixels = std::uint64_t{1} << 24;
// Such a frame stored uncompressed, with room to spare; files past it are not frames.
constexpr std::uintmax_t kMaxFileBytes = std::uintmax_t{64} << 20;

// libpng reports errors through longjmp; the message is kept to throw once back in C++.
struct ErrorSink {
  std::string message;
};

void onError(png_structp png, png_const_charp msg) {
  auto* sink = static_cast<ErrorSink*>(png_get_error_ptr(png));
  sink->message = msg ? msg : "unknown libpng error";
  png_longjmp(png, 1);
}
void onWarning(png_structp, png_const_charp) {}

void appendBytes(png_structp png, png_bytep data, png_size_t n) {
  static_cast<std::string*>(png_get_io_ptr(png))->append(reinterpret_cast<const char*>(data), n);
}
void flushNothing(png_structp) {}

struct Source {
  std::string_view bytes;
  std::size_t pos = 0;
};
void readBytes(png_structp png, png_bytep out, png_size_t n) {
  auto* src = static_cast<Source*>(png_get_io_ptr(png));
  if (src->bytes.size() - src->pos < n) png_error(png, "the data ends before the image does");
  std::memcpy(out, src->bytes.data() + src->pos, n);
  src->pos += n;
}

// Frames are small and written often: fast compression, no filter search.
void encodeInto(png_structp png, png_infop info, int width, int height, const std::uint8_t* rgb,
                std::string* out) {
  png_set_write_fn(png, out, appendBytes, flushNothing);
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height), 8,
               PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, 1);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
  png_write_info(png, info);
  const auto stride = static_cast<std::size_t>(width) * 3;
  for (int row = 0; row < height; ++row) {
    png_write_row(png, const_cast<png_bytep>(rgb + row * stride));
  }
  png_write_end(png, info);
}

// Reads the header and sets up the conversion to 8-bit RGB; returns the row size. No C++
// object with a destructor lives in the frames libpng's longjmp may skip.
void readHeader(png_structp png, png_infop info, Source* src, RgbImage* out) {
  png_set_read_fn(png, src, readBytes);
  png_read_info(png, info);
  const png_uint_32 w = png_get_image_width(png, info), h = png_get_image_height(png, info);
  if (w == 0 || h == 0 || w > kMaxSide || h > kMaxSide) {
    png_error(png, "the image size is out of range (1..16384 pixels a side)");
  }
  if (std::uint64_t{w} * h > kMaxPixels) {
    png_error(png, "the image has more than 16777216 pixels (4096 x 4096)");
  }
  const int bit_depth = png_get_bit_depth(png, info);
  const int color = png_get_color_type(png, info);
  if (bit_depth == 16) png_set_strip_16(png);
  if (color == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (color == PNG_COLOR_TYPE_GRAY && bit_depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  if (color == PNG_COLOR_TYPE_GRAY || color == PNG_COLOR_TYPE_GRAY_ALPHA) png_set_gray_to_rgb(png);
  if (color & PNG_COLOR_MASK_ALPHA) png_set_strip_alpha(png);
  if (png_get_valid(png, info, PNG_INFO_tRNS)) png_set_strip_alpha(png);
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  if (png_get_rowbytes(png, info) != static_cast<png_size_t>(w) * 3) {
    png_error(png, "cannot convert this PNG's pixel format to 8-bit RGB");
  }
  out->width = static_cast<int>(w);
  out->height = static_cast<int>(h);
}

// setjmp lives in these small frames only: they hold no C++ objects, so libpng's longjmp
// skips no destructor and clobbers no local. false: libpng failed (the sink has why).
bool encodeGuarded(png_structp png, png_infop info, int width, int height, const std::uint8_t* rgb,
                   std::string* out) {
  if (setjmp(png_jmpbuf(png))) return false;
  encodeInto(png, info, width, height, rgb, out);
  return true;
}
bool readHeaderGuarded(png_structp png, png_infop info, Source* src, RgbImage* out) {
  if (setjmp(png_jmpbuf(png))) return false;
  readHeader(png, info, src, out);
  return true;
}
bool readRowsGuarded(png_structp png, png_bytep* rows) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_read_image(png, rows);
  png_read_end(png, nullptr);
  return true;
}

}  // namespace

std::string encode(int width, int height, const std::uint8_t* rgb, std::size_t size) {
  if (width <= 0 || height <= 0 ||
      size != static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 3) {
    throw std::invalid_argument("png::encode: an RGB buffer of " + std::to_string(size) +
                                " bytes does not match " + std::to_string(width) + "x" +
                                std::to_string(height) + " pixels");
  }
  ErrorSink sink;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &sink, onError, onWarning);
  if (!png) throw std::runtime_error("png::encode: out of memory");
  png_infop info = png_create_info_struct(png);
  std::string out;
  out.reserve(size / 2);
  const bool ok = info && encodeGuarded(png, info, width, height, rgb, &out);
  png_destroy_write_struct(&png, &info);
  if (!ok) throw std::runtime_error("png::encode: " + sink.message);
  return out;
}

RgbImage decode(std::string_view bytes) {
  if (bytes.size() < 8 || png_sig_cmp(reinterpret_cast<png_const_bytep>(bytes.data()), 0, 8) != 0) {
    throw std::invalid_argument("not a PNG (the first bytes are not the PNG signature)");
  }
  ErrorSink sink;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &sink, onError, onWarning);
  if (!png) throw std::runtime_error("png::decode: out of memory");
  png_infop info = png_create_info_struct(png);
  Source src{bytes, 0};
  RgbImage out;
  bool ok = info && readHeaderGuarded(png, info, &src, &out);
  std::vector<png_bytep> rows;
  if (ok) {
    const auto stride = static_cast<std::size_t>(out.width) * 3;
    out.rgb.resize(stride * static_cast<std::size_t>(out.height));
    rows.resize(static_cast<std::size_t>(out.height));
    for (std::size_t r = 0; r < rows.size(); ++r) rows[r] = out.rgb.data() + r * stride;
    ok = readRowsGuarded(png, rows.data());
  }
  png_destroy_read_struct(&png, &info, nullptr);
  if (!ok) throw std::invalid_argument("damaged PNG: " + sink.message);
  return out;
}

void writeFile(const std::string& path, const RgbImage& image) {
  writeFileAtomically(path, encode(image));
}

RgbImage readFile(const std::string& path) {
  if (const auto problem = fileProblem(path, kMaxFileBytes)) {
    throw std::invalid_argument(path + ": " + *problem);
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + path);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  try {
    return decode(bytes);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(path + ": " + e.what());
  }
}

}  // namespace reach::png
