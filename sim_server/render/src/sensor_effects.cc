#include "reach/render/sensor_effects.h"

// clang-format off
#include <cstdio>  // jpeglib.h uses FILE and size_t without including their headers
#include <jpeglib.h>
#include <jerror.h>
// clang-format on

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include <algorithm>
#include <array>
#include <cmath>
#include <csetjmp>
#include <cstddef>
#include <new>
#include <stdexcept>
#include <string>
#include <vector>

#include "reach/common/rng.h"
#include "sensor_normal.h"

namespace reach::render {
namespace {

// "SENSOR": the noise stream of a frame seed, apart from whatever else that seed drives.
constexpr std::uint64_t kNoiseStream = 0x53454e534f52ULL;

void requireRange(double value, double hi, const char* name, const char* range) {
  if (!std::isfinite(value) || value < 0.0 || value > hi) {
    throw std::invalid_argument(std::string("sensor ") + name + " must be finite and in " + range +
                                ", got " + std::to_string(value));
  }
}

// ---- blur ----

// Weights in units of 2^-14, summing to exactly 2^14 so that a flat image stays flat; 14 bits
// keep every product of the two passes inside 16 x 16 -> 32 bits, which vectorises on SSE2.
constexpr int kWeightBits = 14;
// The horizontal pass keeps 6 bits below the level for the vertical one, rounding once at the
// end rather than twice; 6, not more, so that the sum of two taps the symmetric kernel weighs
// alike still fits 16 bits.
constexpr int kMidBits = 6;
constexpr int kMaxRadius = 15;  // ceil(3 * 5)

int gaussianWeights(double sigma, std::array<std::int16_t, 2 * kMaxRadius + 1>& w) {
  const int radius = std::min(kMaxRadius, static_cast<int>(std::ceil(3.0 * sigma)));
  std::array<double, 2 * kMaxRadius + 1> g{};
  double sum = 0.0;
  for (int k = -radius; k <= radius; ++k) {
    g[k + radius] = std::exp(-static_cast<double>(k * k) / (2.0 * sigma * sigma));
    sum += g[k + radius];
  }
  int total = 0;
  for (int k = 0; k <= 2 * radius; ++k) {
    w[k] = static_cast<std::int16_t>(std::floor((1 << kWeightBits) * g[k] / sum + 0.5));
    total += w[k];
  }
  w[radius] = static_cast<std::int16_t>(w[radius] + (1 << kWeightBits) - total);
  return radius;
}

// out[i] = round(sum / 2^kShift), sum = w[r] * centre[i] + sum_{k < r} w[k] * (lo[k][i] +
// hi[k][i]): the symmetric kernel with its mirror taps folded first (one multiply per pair).
// Each lo + hi fits 16 bits and each product 32, so SSE2 multiplies and adds two folded taps at
// once (pmaddwd), the sums staying in registers across the taps. Out is int16_t (the
// horizontal pass) or uint8_t (the vertical one, clamped to 255).
template <int kShift, typename Out>
void foldedTaps(const std::int16_t* const* lo, const std::int16_t* const* hi,
                const std::int16_t* centre, const std::int16_t* w, int r, std::size_t n, Out* out) {
  constexpr std::int32_t kHalf = 1 << (kShift - 1);
  std::size_t i = 0;
#if defined(__SSE2__) && !defined(REACH_SENSOR_SCALAR)
  const auto load = [](const std::int16_t* p) {
    return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
  };
  const auto pair = [](std::int16_t w0, std::int16_t w1) {
    const std::uint32_t bits = (static_cast<std::uint32_t>(static_cast<std::uint16_t>(w1)) << 16) |
                               static_cast<std::uint16_t>(w0);
    return _mm_set1_epi32(static_cast<int>(bits));
  };
  const __m128i half = _mm_set1_epi32(kHalf);
  for (; i + 8 <= n; i += 8) {
    __m128i sum_lo = half;
    __m128i sum_hi = half;
    const auto add = [&](__m128i s0, __m128i s1, __m128i weights) {
      sum_lo = _mm_add_epi32(sum_lo, _mm_madd_epi16(_mm_unpacklo_epi16(s0, s1), weights));
      sum_hi = _mm_add_epi32(sum_hi, _mm_madd_epi16(_mm_unpackhi_epi16(s0, s1), weights));
    };
    int k = 0;
    for (; k + 1 < r; k += 2) {
      add(_mm_add_epi16(load(lo[k] + i), load(hi[k] + i)),
          _mm_add_epi16(load(lo[k + 1] + i), load(hi[k + 1] + i)), pair(w[k], w[k + 1]));
    }
    if (k < r) {
      add(_mm_add_epi16(load(lo[k] + i), load(hi[k] + i)), load(centre + i), pair(w[k], w[r]));
    } else {
      add(load(centre + i), _mm_setzero_si128(), pair(w[r], 0));
    }
    const __m128i packed =
        _mm_packs_epi32(_mm_srai_epi32(sum_lo, kShift), _mm_srai_epi32(sum_hi, kShift));
    if constexpr (sizeof(Out) == 2) {
      _mm_storeu_si128(reinterpret_cast<__m128i*>(out + i), packed);
    } else {
      _mm_storel_epi64(reinterpret_cast<__m128i*>(out + i), _mm_packus_epi16(packed, packed));
    }
  }
#endif
  for (; i < n; ++i) {
    std::int32_t sum = kHalf + w[r] * centre[i];
    for (int k = 0; k < r; ++k) sum += w[k] * static_cast<std::int16_t>(lo[k][i] + hi[k][i]);
    // Every weight and input is non-negative: only the top needs the packs' saturation.
    out[i] = static_cast<Out>(sizeof(Out) == 1 ? std::min(sum >> kShift, 255) : sum >> kShift);
  }
}

void blur(double sigma, Image& image) {
  std::array<std::int16_t, 2 * kMaxRadius + 1> w{};
  const int r = gaussianWeights(sigma, w);
  const int width = image.width;
  const int height = image.height;
  const std::size_t stride = 3 * static_cast<std::size_t>(width);
  thread_local std::vector<std::int16_t> padded;  // one row, r clamped pixels each side
  thread_local std::vector<std::int16_t> mid;     // the horizontal pass, in 2^-kMidBits levels
  padded.resize(stride + 6 * static_cast<std::size_t>(r));
  mid.resize(stride * height);
  // Raw pointers: each thread_local access may go through its initialisation guard.
  std::int16_t* pad = padded.data();
  std::int16_t* mids = mid.data();
  std::uint8_t* rgb = image.rgb.data();
  std::array<const std::int16_t*, kMaxRadius> lo{};  // the taps left of (above) the centre
  std::array<const std::int16_t*, kMaxRadius> hi{};  // and their mirrors

  for (int y = 0; y < height; ++y) {
    const std::uint8_t* in = rgb + y * stride;
    for (std::size_t i = 0; i < stride; ++i) pad[3 * r + i] = in[i];
    for (int j = 0; j < r; ++j) {  // clamp to edge
      for (int c = 0; c < 3; ++c) {
        pad[3 * j + c] = in[c];
        pad[3 * (r + width + j) + c] = in[stride - 3 + c];
      }
    }
    for (int k = 0; k < r; ++k) {
      lo[k] = pad + 3 * k;
      hi[k] = pad + 3 * (2 * r - k);
    }
    foldedTaps<kWeightBits - kMidBits>(lo.data(), hi.data(), pad + 3 * r, w.data(), r, stride,
                                       mids + y * stride);
  }
  for (int y = 0; y < height; ++y) {
    for (int k = 0; k < r; ++k) {
      lo[k] = mids + std::clamp(y + k - r, 0, height - 1) * stride;
      hi[k] = mids + std::clamp(y + r - k, 0, height - 1) * stride;
    }
    foldedTaps<kWeightBits + kMidBits>(lo.data(), hi.data(), mids + y * stride, w.data(), r, stride,
                                       rgb + y * stride);
  }
}

// ---- noise ----

// The noise of a value x with normal draw z (fixed point, z * 2^kFracBits): with
// variance = a + b * x, where a = noise_sigma^2 and b = shot_noise, both in units of 2^-12,
// sd * z * 2^18 = sqrt(variance) * z, rounded to the nearest integer (ties to even) in
// single precision, then x + that / 2^18 rounded and clamped. b * x is exact in a float (at most
// 23 bits), so a compiler that fuses the multiply and add computes the same sum; sqrt and
// each product and sum are IEEE operations, rounded alike in SSE and in scalar code.
constexpr int kNoiseShift = 6 + detail::NormalSampler::kFracBits;

inline std::uint8_t noisyScalar(std::uint8_t x, std::int32_t z, float a, float b) {
  const float product = b * static_cast<float>(x);
  const float sd = std::sqrt(a + product);
  const auto noise = static_cast<std::int32_t>(std::nearbyint(sd * static_cast<float>(z)));
  const std::int32_t level =
      ((static_cast<std::int32_t>(x) << kNoiseShift) + noise + (1 << (kNoiseShift - 1))) >>
      kNoiseShift;
  return static_cast<std::uint8_t>(std::clamp(level, 0, 255));
}

void addNoise(double read_sigma, double shot, std::uint64_t seed, Image& image) {
  const auto a = static_cast<float>(std::floor(read_sigma * read_sigma * 4096.0 + 0.5));
  const auto b = static_cast<float>(std::floor(shot * 4096.0 + 0.5));
  // Every value takes its draw, noisy or not, so a pixel's noise does not depend on the others.
  const std::size_t n = image.rgb.size();
  thread_local std::vector<std::int32_t> draws;
  draws.resize(n);
  std::int32_t* z = draws.data();
  Rng rng = Rng::derived(seed, kNoiseStream);
  detail::NormalSampler::fill(rng, z, n);
  std::uint8_t* v = image.rgb.data();
  std::size_t i = 0;
#if defined(__SSE2__) && !defined(REACH_SENSOR_SCALAR)  // the latter: to test the two agree
  const __m128i zero = _mm_setzero_si128();
  const __m128i half = _mm_set1_epi32(1 << (kNoiseShift - 1));
  const __m128 av = _mm_set1_ps(a);
  const __m128 bv = _mm_set1_ps(b);
  for (; i + 16 <= n; i += 16) {
    const __m128i x8 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(v + i));
    const __m128i lo16 = _mm_unpacklo_epi8(x8, zero);
    const __m128i hi16 = _mm_unpackhi_epi8(x8, zero);
    const __m128i x32[4] = {_mm_unpacklo_epi16(lo16, zero), _mm_unpackhi_epi16(lo16, zero),
                            _mm_unpacklo_epi16(hi16, zero), _mm_unpackhi_epi16(hi16, zero)};
    __m128i level[4];
    for (int k = 0; k < 4; ++k) {
      const __m128 sd = _mm_sqrt_ps(_mm_add_ps(av, _mm_mul_ps(bv, _mm_cvtepi32_ps(x32[k]))));
      const __m128 zf =
          _mm_cvtepi32_ps(_mm_loadu_si128(reinterpret_cast<const __m128i*>(z + i + 4 * k)));
      const __m128i noise = _mm_cvtps_epi32(_mm_mul_ps(sd, zf));
      level[k] = _mm_srai_epi32(
          _mm_add_epi32(_mm_slli_epi32(x32[k], kNoiseShift), _mm_add_epi32(noise, half)),
          kNoiseShift);
    }
    // Saturating packs: the clamp to [0, 255].
    const __m128i out =
        _mm_packus_epi16(_mm_packs_epi32(level[0], level[1]), _mm_packs_epi32(level[2], level[3]));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(v + i), out);
  }
#endif
  for (; i < n; ++i) v[i] = noisyScalar(v[i], z[i], a, b);
}

// ---- JPEG ----

struct ErrorManager {
  jpeg_error_mgr pub;
  std::jmp_buf jump;
  char message[JMSG_LENGTH_MAX];
};

// libjpeg's own error_exit calls exit(); this returns to the setjmp of the call in progress.
[[noreturn]] void jumpBack(j_common_ptr cinfo) {
  auto* err = reinterpret_cast<ErrorManager*>(cinfo->err);
  (*cinfo->err->format_message)(cinfo, err->message);
  std::longjmp(err->jump, 1);
}

// Warnings (corrupt-data notices) would go to stderr; a frame codec has no business there.
void ignoreMessage(j_common_ptr) {}

// Compressed bytes go to a vector that only grows, so a repeated frame size writes into memory
// the previous frame already had.
struct VectorDestination {
  jpeg_destination_mgr pub;
  std::vector<std::uint8_t>* bytes;
  std::size_t used;
};

void initDestination(j_compress_ptr cinfo) {
  auto* d = reinterpret_cast<VectorDestination*>(cinfo->dest);
  d->pub.next_output_byte = d->bytes->data();
  d->pub.free_in_buffer = d->bytes->size();
}

boolean growDestination(j_compress_ptr cinfo) {
  auto* d = reinterpret_cast<VectorDestination*>(cinfo->dest);
  const std::size_t full = d->bytes->size();
  bool failed = false;
  try {
    d->bytes->resize(2 * full);
  } catch (const std::bad_alloc&) {
    failed = true;  // no longjmp out of a handler: it would skip the exception's cleanup
  }
  if (failed) ERREXIT(cinfo, JERR_OUT_OF_MEMORY);
  d->pub.next_output_byte = d->bytes->data() + full;
  d->pub.free_in_buffer = d->bytes->size() - full;
  return TRUE;
}

void termDestination(j_compress_ptr cinfo) {
  auto* d = reinterpret_cast<VectorDestination*>(cinfo->dest);
  d->used = d->bytes->size() - d->pub.free_in_buffer;
}

// One encoder and one decoder per thread, kept between frames: libjpeg then reuses their
// permanent allocations (tables, source manager) and only its per-image pool comes and goes.
class JpegCodec {
 public:
  JpegCodec() {
    enc_.err = jpeg_std_error(&err_.pub);
    err_.pub.error_exit = jumpBack;
    err_.pub.output_message = ignoreMessage;
    dec_.err = &err_.pub;
    if (setjmp(err_.jump)) {
      jpeg_destroy_compress(&enc_);  // harmless on a struct that was never created
      jpeg_destroy_decompress(&dec_);
      throw std::runtime_error(std::string("JPEG codec: ") + err_.message);
    }
    jpeg_create_compress(&enc_);
    jpeg_create_decompress(&dec_);
    dest_.pub.init_destination = initDestination;
    dest_.pub.empty_output_buffer = growDestination;
    dest_.pub.term_destination = termDestination;
    dest_.bytes = &bytes_;
    enc_.dest = &dest_.pub;
  }
  ~JpegCodec() {
    jpeg_destroy_compress(&enc_);
    jpeg_destroy_decompress(&dec_);
  }
  JpegCodec(const JpegCodec&) = delete;
  JpegCodec& operator=(const JpegCodec&) = delete;

  void roundTrip(int quality, Image& image) {
    const auto height = static_cast<JDIMENSION>(image.height);
    const std::size_t stride = 3 * static_cast<std::size_t>(image.width);
    rows_.resize(height);
    for (JDIMENSION y = 0; y < height; ++y) rows_[y] = image.rgb.data() + y * stride;
    // Room for a typical frame at once; a noisy frame at quality 100 may still grow it.
    if (bytes_.size() < stride * height + 4096) bytes_.resize(stride * height + 4096);

    // Only libjpeg's frames and trivially destructible locals lie between here and a longjmp.
    if (setjmp(err_.jump)) {
      jpeg_abort_compress(&enc_);
      jpeg_abort_decompress(&dec_);
      throw std::runtime_error(std::string("JPEG round trip: ") + err_.message);
    }
    enc_.image_width = static_cast<JDIMENSION>(image.width);
    enc_.image_height = height;
    enc_.input_components = 3;
    enc_.in_color_space = JCS_RGB;
    jpeg_set_defaults(&enc_);
    jpeg_set_quality(&enc_, quality, TRUE);
    // 4:2:0, as jpeg_set_defaults has it today; stated so a library with other defaults
    // gives the same artefacts.
    enc_.comp_info[0].h_samp_factor = 2;
    enc_.comp_info[0].v_samp_factor = 2;
    jpeg_start_compress(&enc_, TRUE);
    while (enc_.next_scanline < height) {
      jpeg_write_scanlines(&enc_, rows_.data() + enc_.next_scanline, height - enc_.next_scanline);
    }
    jpeg_finish_compress(&enc_);

    jpeg_mem_src(&dec_, bytes_.data(), dest_.used);
    jpeg_read_header(&dec_, TRUE);
    dec_.out_color_space = JCS_RGB;
    jpeg_start_decompress(&dec_);
    if (dec_.output_width != enc_.image_width || dec_.output_height != height ||
        dec_.output_components != 3) {
      jpeg_abort_decompress(&dec_);
      throw std::runtime_error("JPEG round trip: the decoder's image is not the encoder's");
    }
    while (dec_.output_scanline < height) {
      jpeg_read_scanlines(&dec_, rows_.data() + dec_.output_scanline,
                          height - dec_.output_scanline);
    }
    jpeg_finish_decompress(&dec_);
  }

 private:
  ErrorManager err_{};
  jpeg_compress_struct enc_{};
  jpeg_decompress_struct dec_{};
  VectorDestination dest_{};
  std::vector<std::uint8_t> bytes_;
  std::vector<JSAMPROW> rows_;
};

}  // namespace

void validateSensor(const sim::SensorParams& p) {
  requireRange(p.blur_sigma_px, 5.0, "blur_sigma_px", "[0, 5]");
  requireRange(p.noise_sigma, 64.0, "noise_sigma", "[0, 64]");
  requireRange(p.shot_noise, 4.0, "shot_noise", "[0, 4]");
  requireRange(p.jpeg_quality, 100.0, "jpeg_quality", "[0, 100]");
}

void applySensor(const sim::SensorParams& p, std::uint64_t seed, Image& image) {
  validateSensor(p);
  if (!p.any()) return;
  if (image.width < 0 || image.height < 0 ||
      image.rgb.size() != 3 * static_cast<std::size_t>(image.width) * image.height) {
    throw std::invalid_argument("sensor: image of " + std::to_string(image.width) + "x" +
                                std::to_string(image.height) + " pixels holds " +
                                std::to_string(image.rgb.size()) + " rgb bytes");
  }
  if (image.rgb.empty()) return;
  if (p.blur_sigma_px > 0.0f) blur(p.blur_sigma_px, image);
  if (p.noise_sigma > 0.0f || p.shot_noise > 0.0f) {
    addNoise(p.noise_sigma, p.shot_noise, seed, image);
  }
  if (p.jpeg_quality > 0) {
    thread_local JpegCodec codec;
    codec.roundTrip(p.jpeg_quality, image);
  }
}

}  // namespace reach::render
