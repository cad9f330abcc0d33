// AVX2/FMA kernels behind gemm.h. Every function that uses AVX2 carries the target attribute
// itself (no #pragma GCC target, no -mavx2): anything else this file instantiates stays baseline
// code, so nothing compiled here can replace a baseline definition at link time.
//
// W*X and dY*X^T use an outer-product micro-kernel: a 16 x 6 tile of C in 12 ymm accumulators,
// per step one column slice of A (2 loads) times 6 broadcast B entries. W^T*dY reads W's columns
// directly as dot products (a 4 x 3 tile of C, 12 accumulators, reduced horizontally at the end),
// which needs no transposed copy of W. Edge tiles use the same kernels with masked loads.
#include "reach/nn/gemm.h"
#include "reach/nn/simd_dispatch.h"

#if defined(__x86_64__) || defined(__i386__)
// GCC 12's AVX-512 headers initialise their "undefined" registers from themselves, which
// -Wuninitialized reports at every use; the warning's location is the header.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <immintrin.h>
#pragma GCC diagnostic pop

#define REACH_AVX2 __attribute__((target("avx2,fma")))

namespace reach::nn::avx2 {
namespace {

constexpr int kDotRows = 4, kDotCols = 3;  // dot-product tile

// Lanes [0, valid) set; valid <= 0 gives none, valid >= 8 all.
REACH_AVX2 inline __m256i laneMask(Index valid) {
  const __m256i lanes = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const int v = valid < 0 ? 0 : (valid > 8 ? 8 : static_cast<int>(valid));
  return _mm256_cmpgt_epi32(_mm256_set1_epi32(v), lanes);
}

template <bool Masked>
REACH_AVX2 inline __m256 load8(const float* p, __m256i mask) {
  if constexpr (Masked) {
    return _mm256_maskload_ps(p, mask);
  } else {
    return _mm256_loadu_ps(p);
  }
}

template <bool Masked>
REACH_AVX2 inline void store8(float* p, __m256i mask, __m256 x) {
  if constexpr (Masked) {
    _mm256_maskstore_ps(p, mask, x);
  } else {
    _mm256_storeu_ps(p, x);
  }
}

// What happens to an outer-product tile after the k loop.
struct Epilogue {
  const float* bias;  // added per row when set
  bool relu;
  bool accumulate;  // C += tile instead of C = tile
};

// C tile (8*MV x NR, rows beyond `rows` untouched when Masked) from A (rows x k, column p at
// a + p*lda) and B (k x NR): B(p, j) is b[p + j*ldb], or b[p*ldb + j] when BT.
template <int MV, int NR, bool BT, bool Masked>
REACH_AVX2 void outerTile(Index k, const float* a, Index lda, const float* b, Index ldb, float* c,
                          Index ldc, Index rows, const Epilogue& ep) {
  __m256i mask[MV];
  __m256 acc[MV][NR];
#pragma GCC unroll 2
  for (int v = 0; v < MV; ++v) {
    mask[v] = laneMask(rows - 8 * v);
#pragma GCC unroll 6
    for (int j = 0; j < NR; ++j) acc[v][j] = _mm256_setzero_ps();
  }
  for (Index p = 0; p < k; ++p) {
    __m256 av[MV];
#pragma GCC unroll 2
    for (int v = 0; v < MV; ++v) av[v] = load8<Masked>(a + p * lda + 8 * v, mask[v]);
#pragma GCC unroll 6
    for (int j = 0; j < NR; ++j) {
      const __m256 bj = _mm256_broadcast_ss(BT ? b + p * ldb + j : b + p + j * ldb);
#pragma GCC unroll 2
      for (int v = 0; v < MV; ++v) acc[v][j] = _mm256_fmadd_ps(av[v], bj, acc[v][j]);
    }
  }
  const __m256 zero = _mm256_setzero_ps();
#pragma GCC unroll 2
  for (int v = 0; v < MV; ++v) {
    const __m256 bias = ep.bias ? load8<Masked>(ep.bias + 8 * v, mask[v]) : zero;
#pragma GCC unroll 6
    for (int j = 0; j < NR; ++j) {
      float* cp = c + j * ldc + 8 * v;
      __m256 x = acc[v][j];
      if (ep.accumulate) x = _mm256_add_ps(load8<Masked>(cp, mask[v]), x);
      if (ep.bias) x = _mm256_add_ps(x, bias);
      if (ep.relu) x = _mm256_max_ps(x, zero);
      store8<Masked>(cp, mask[v], x);
    }
  }
}

// C (m x n) (+)= A (m x k) * op(B) with the epilogue, in bands of 2 x K::kLanes rows, each
// across all n columns in tiles of K::kCols (the last one narrower): K::tile is the kernel
// of one register width (Narrow, wide::Wide). Baseline code: only the kernels need the ISA.
// The last tile of a band: NR = cols columns, for any cols below K::kCols.
template <typename K, int MV, bool BT, bool Masked, int NR = K::kCols - 1>
void edgeTile(Index cols, Index k, const float* a, Index lda, const float* b, Index ldb, float* c,
              Index ldc, Index rows, const Epilogue& ep) {
  if constexpr (NR >= 1) {
    if (cols == NR) {
      K::template tile<MV, NR, BT, Masked>(k, a, lda, b, ldb, c, ldc, rows, ep);
    } else {
      edgeTile<K, MV, BT, Masked, NR - 1>(cols, k, a, lda, b, ldb, c, ldc, rows, ep);
    }
  }
}

template <typename K, int MV, bool BT, bool Masked>
void outerBand(Index n, Index k, const float* a, Index lda, const float* b, Index ldb, float* c,
               Index ldc, Index rows, const Epilogue& ep) {
  const Index bstep = BT ? 1 : ldb;
  Index j = 0;
  for (; j + K::kCols <= n; j += K::kCols) {
    K::template tile<MV, K::kCols, BT, Masked>(k, a, lda, b + j * bstep, ldb, c + j * ldc, ldc,
                                               rows, ep);
  }
  if (j < n)
    edgeTile<K, MV, BT, Masked>(n - j, k, a, lda, b + j * bstep, ldb, c + j * ldc, ldc, rows, ep);
}

template <typename K, bool BT>
void outerProduct(Index m, Index n, Index k, const float* a, Index lda, const float* b, Index ldb,
                  float* c, Index ldc, Epilogue ep) {
  constexpr Index lanes = K::kLanes, band = 2 * K::kLanes;
  const float* bias = ep.bias;
  for (Index i = 0; i < m; i += band) {
    const Index rows = m - i < band ? m - i : band;
    ep.bias = bias ? bias + i : nullptr;
    const float* ai = a + i;
    float* ci = c + i;
    if (rows == band) {
      outerBand<K, 2, BT, false>(n, k, ai, lda, b, ldb, ci, ldc, rows, ep);
    } else if (rows == lanes) {
      outerBand<K, 1, BT, false>(n, k, ai, lda, b, ldb, ci, ldc, rows, ep);
    } else if (rows > lanes) {
      outerBand<K, 2, BT, true>(n, k, ai, lda, b, ldb, ci, ldc, rows, ep);
    } else {
      outerBand<K, 1, BT, true>(n, k, ai, lda, b, ldb, ci, ldc, rows, ep);
    }
  }
}

struct Narrow {
  static constexpr int kLanes = 8, kCols = 6;  // a 16 x 6 tile in 12 of the 16 ymm registers
  template <int MV, int NR, bool BT, bool Masked>
  REACH_AVX2 static void tile(Index k, const float* a, Index lda, const float* b, Index ldb,
                              float* c, Index ldc, Index rows, const Epilogue& ep) {
    outerTile<MV, NR, BT, Masked>(k, a, lda, b, ldb, c, ldc, rows, ep);
  }
};

// [sum(a0), sum(a1), sum(a2), sum(a3)].
REACH_AVX2 inline __m128 sum4(__m256 a0, __m256 a1, __m256 a2, __m256 a3) {
  const __m256 t = _mm256_hadd_ps(_mm256_hadd_ps(a0, a1), _mm256_hadd_ps(a2, a3));
  return _mm_add_ps(_mm256_castps256_ps128(t), _mm256_extractf128_ps(t, 1));
}

// Column j of a dot tile: the MI dot products from their accumulators, ReLU-masked by relu_j
// when given, stored at cj.
template <int MI>
REACH_AVX2 inline void storeDots(__m256 a0, __m256 a1, __m256 a2, __m256 a3, float* cj,
                                 const float* relu_j) {
  const __m128i rows = _mm256_castsi256_si128(laneMask(MI));
  __m128 s = sum4(a0, a1, a2, a3);
  if (relu_j) {
    const __m128 below = MI == kDotRows ? _mm_loadu_ps(relu_j) : _mm_maskload_ps(relu_j, rows);
    s = _mm_and_ps(s, _mm_cmpgt_ps(below, _mm_setzero_ps()));
  }
  if constexpr (MI == kDotRows) {
    _mm_storeu_ps(cj, s);
  } else {
    _mm_maskstore_ps(cj, rows, s);
  }
}

// C tile (MI x NJ) with C(i, j) = dot(a column i, b column j) over k, optionally ReLU-masked.
template <int MI, int NJ>
REACH_AVX2 void dotTile(Index k, const float* a, Index lda, const float* b, Index ldb, float* c,
                        Index ldc, const float* relu_out, Index ldr) {
  __m256 acc[kDotRows][NJ];
#pragma GCC unroll 4
  for (int i = 0; i < kDotRows; ++i) {
#pragma GCC unroll 3
    for (int j = 0; j < NJ; ++j) acc[i][j] = _mm256_setzero_ps();
  }
  Index p = 0;
  for (; p + 8 <= k; p += 8) {
    __m256 bv[NJ];
#pragma GCC unroll 3
    for (int j = 0; j < NJ; ++j) bv[j] = _mm256_loadu_ps(b + j * ldb + p);
#pragma GCC unroll 4
    for (int i = 0; i < MI; ++i) {
      const __m256 av = _mm256_loadu_ps(a + i * lda + p);
#pragma GCC unroll 3
      for (int j = 0; j < NJ; ++j) acc[i][j] = _mm256_fmadd_ps(av, bv[j], acc[i][j]);
    }
  }
  if (p < k) {
    const __m256i mask = laneMask(k - p);
    __m256 bv[NJ];
#pragma GCC unroll 3
    for (int j = 0; j < NJ; ++j) bv[j] = _mm256_maskload_ps(b + j * ldb + p, mask);
#pragma GCC unroll 4
    for (int i = 0; i < MI; ++i) {
      const __m256 av = _mm256_maskload_ps(a + i * lda + p, mask);
#pragma GCC unroll 3
      for (int j = 0; j < NJ; ++j) acc[i][j] = _mm256_fmadd_ps(av, bv[j], acc[i][j]);
    }
  }
#pragma GCC unroll 3
  for (int j = 0; j < NJ; ++j) {
    storeDots<MI>(acc[0][j], acc[1][j], acc[2][j], acc[3][j], c + j * ldc,
                  relu_out ? relu_out + j * ldr : nullptr);
  }
}

// All column tiles of one band of MI rows of C.
template <int MI>
REACH_AVX2 void dotBand(Index n, Index k, const float* a, Index lda, const float* b, Index ldb,
                        float* c, Index ldc, const float* relu_out, Index ldr) {
  Index j = 0;
  for (; j + kDotCols <= n; j += kDotCols) {
    dotTile<MI, kDotCols>(k, a, lda, b + j * ldb, ldb, c + j * ldc, ldc,
                          relu_out ? relu_out + j * ldr : nullptr, ldr);
  }
  const float* r = relu_out ? relu_out + j * ldr : nullptr;
  if (n - j == 2) dotTile<MI, 2>(k, a, lda, b + j * ldb, ldb, c + j * ldc, ldc, r, ldr);
  if (n - j == 1) dotTile<MI, 1>(k, a, lda, b + j * ldb, ldb, c + j * ldc, ldc, r, ldr);
}

// dX = W^T * dY in bands of kDotRows rows (the last one narrower), each by K::band of one
// register width (NarrowDots, wide::WideDots). Baseline code: only the kernels need the ISA.
template <typename K>
void gradInput(Index m, Index n, Index k, const float* w, Index ldw, const float* dy, Index lddy,
               float* dx, Index lddx, const float* relu_out, Index ldr) {
  Index i = 0;
  for (; i + kDotRows <= m; i += kDotRows) {
    K::template band<kDotRows>(n, k, w + i * ldw, ldw, dy, lddy, dx + i, lddx,
                               relu_out ? relu_out + i : nullptr, ldr);
  }
  const float* wi = w + i * ldw;
  const float* r = relu_out ? relu_out + i : nullptr;
  switch (m - i) {
    case 3:
      K::template band<3>(n, k, wi, ldw, dy, lddy, dx + i, lddx, r, ldr);
      break;
    case 2:
      K::template band<2>(n, k, wi, ldw, dy, lddy, dx + i, lddx, r, ldr);
      break;
    case 1:
      K::template band<1>(n, k, wi, ldw, dy, lddy, dx + i, lddx, r, ldr);
      break;
    default:
      break;
  }
}

struct NarrowDots {
  template <int MI>
  REACH_AVX2 static void band(Index n, Index k, const float* a, Index lda, const float* b,
                              Index ldb, float* c, Index ldc, const float* relu_out, Index ldr) {
    dotBand<MI>(n, k, a, lda, b, ldb, c, ldc, relu_out, ldr);
  }
};

// Row sums of dY (m x k) added to db, 32 rows per pass over the columns.
REACH_AVX2 void addRowSums(Index m, Index k, const float* dy, Index lddy, float* db) {
  for (Index i = 0; i < m; i += 32) {
    __m256i mask[4];
    __m256 acc[4];
#pragma GCC unroll 4
    for (int v = 0; v < 4; ++v) {
      mask[v] = laneMask(m - i - 8 * v);
      acc[v] = _mm256_setzero_ps();
    }
    for (Index p = 0; p < k; ++p) {
      const float* col = dy + p * lddy + i;
#pragma GCC unroll 4
      for (int v = 0; v < 4; ++v) {
        acc[v] = _mm256_add_ps(acc[v], _mm256_maskload_ps(col + 8 * v, mask[v]));
      }
    }
#pragma GCC unroll 4
    for (int v = 0; v < 4; ++v) {
      float* out = db + i + 8 * v;
      _mm256_maskstore_ps(out, mask[v], _mm256_add_ps(_mm256_maskload_ps(out, mask[v]), acc[v]));
    }
  }
}

struct AdamConstants {
  float beta1, beta2, step, inv_sqrt_c2, eps;
};

// Masked stores are slow on some CPUs, so only the tail uses them.
template <bool Masked>
REACH_AVX2 inline void adamLanes(const AdamConstants& c, __m256i mask, float* value,
                                 const float* grad, float* m, float* v) {
  const __m256 g = load8<Masked>(grad, mask);
  const __m256 mi = _mm256_fmadd_ps(_mm256_set1_ps(c.beta1), load8<Masked>(m, mask),
                                    _mm256_mul_ps(_mm256_set1_ps(1.0f - c.beta1), g));
  const __m256 vi =
      _mm256_fmadd_ps(_mm256_set1_ps(c.beta2), load8<Masked>(v, mask),
                      _mm256_mul_ps(_mm256_set1_ps(1.0f - c.beta2), _mm256_mul_ps(g, g)));
  const __m256 denom =
      _mm256_fmadd_ps(_mm256_sqrt_ps(vi), _mm256_set1_ps(c.inv_sqrt_c2), _mm256_set1_ps(c.eps));
  const __m256 x = load8<Masked>(value, mask);
  store8<Masked>(m, mask, mi);
  store8<Masked>(v, mask, vi);
  store8<Masked>(value, mask,
                 _mm256_sub_ps(x, _mm256_div_ps(_mm256_mul_ps(_mm256_set1_ps(c.step), mi), denom)));
}

// ---- The same kernels on 512-bit registers (simd::useWide) ----
// Each zmm lane does exactly what one ymm lane of the kernels above does, in the same order:
// the outer-product tile has 32 rows in 2 zmm per column instead of 16 in 2 ymm, the dot tile
// holds two of the 256-bit tile's columns in the halves of one zmm and reduces each half as
// above, Adam updates 16 parameters per step. The results are the same bit for bit.
#define REACH_AVX512 __attribute__((target("avx2,fma,avx512f,avx512dq")))

namespace wide {

REACH_AVX512 inline __mmask16 laneMask(Index valid) {
  const int v = valid < 0 ? 0 : (valid > 16 ? 16 : static_cast<int>(valid));
  return static_cast<__mmask16>((1u << v) - 1u);
}

template <bool Masked>
REACH_AVX512 inline __m512 load16(const float* p, __mmask16 mask) {
  if constexpr (Masked) {
    return _mm512_maskz_loadu_ps(mask, p);
  } else {
    return _mm512_loadu_ps(p);
  }
}

template <bool Masked>
REACH_AVX512 inline void store16(float* p, __mmask16 mask, __m512 x) {
  if constexpr (Masked) {
    _mm512_mask_storeu_ps(p, mask, x);
  } else {
    _mm512_storeu_ps(p, x);
  }
}

// As avx2's outerTile, with 16 rows per register.
template <int MV, int NR, bool BT, bool Masked>
REACH_AVX512 void outerTile(Index k, const float* a, Index lda, const float* b, Index ldb, float* c,
                            Index ldc, Index rows, const Epilogue& ep) {
  __mmask16 mask[MV];
  __m512 acc[MV][NR];
#pragma GCC unroll 2
  for (int v = 0; v < MV; ++v) {
    mask[v] = laneMask(rows - 16 * v);
#pragma GCC unroll 16
    for (int j = 0; j < NR; ++j) acc[v][j] = _mm512_setzero_ps();
  }
  for (Index p = 0; p < k; ++p) {
    __m512 av[MV];
#pragma GCC unroll 2
    for (int v = 0; v < MV; ++v) av[v] = load16<Masked>(a + p * lda + 16 * v, mask[v]);
#pragma GCC unroll 16
    for (int j = 0; j < NR; ++j) {
      const __m512 bj = _mm512_set1_ps(BT ? b[p * ldb + j] : b[p + j * ldb]);
#pragma GCC unroll 2
      for (int v = 0; v < MV; ++v) acc[v][j] = _mm512_fmadd_ps(av[v], bj, acc[v][j]);
    }
  }
  const __m512 zero = _mm512_setzero_ps();
#pragma GCC unroll 2
  for (int v = 0; v < MV; ++v) {
    const __m512 bias = ep.bias ? load16<Masked>(ep.bias + 16 * v, mask[v]) : zero;
#pragma GCC unroll 16
    for (int j = 0; j < NR; ++j) {
      float* cp = c + j * ldc + 16 * v;
      __m512 x = acc[v][j];
      if (ep.accumulate) x = _mm512_add_ps(load16<Masked>(cp, mask[v]), x);
      if (ep.bias) x = _mm512_add_ps(x, bias);
      if (ep.relu) x = _mm512_max_ps(x, zero);
      store16<Masked>(cp, mask[v], x);
    }
  }
}

struct Wide {
  static constexpr int kLanes = 16, kCols = 8;  // a 32 x 8 tile in 16 of the 32 zmm registers
  template <int MV, int NR, bool BT, bool Masked>
  REACH_AVX512 static void tile(Index k, const float* a, Index lda, const float* b, Index ldb,
                                float* c, Index ldc, Index rows, const Epilogue& ep) {
    wide::outerTile<MV, NR, BT, Masked>(k, a, lda, b, ldb, c, ldc, rows, ep);
  }
};

// 256-bit halves: [lo; hi].
REACH_AVX512 inline __m512 pair(__m256 lo, __m256 hi) {
  return _mm512_insertf32x8(_mm512_castps256_ps512(lo), hi, 1);
}
REACH_AVX512 inline __m256 half(__m512 x, int h) {
  return h == 0 ? _mm512_castps512_ps256(x) : _mm512_extractf32x8_ps(x, 1);
}

// avx2's dotTile<MI, 2P>: columns 2q and 2q + 1 share the zmm acc[i][q].
template <int MI, int P>
REACH_AVX512 void dotTilePairs(Index k, const float* a, Index lda, const float* b, Index ldb,
                               float* c, Index ldc, const float* relu_out, Index ldr) {
  __m512 acc[kDotRows][P];
#pragma GCC unroll 4
  for (int i = 0; i < kDotRows; ++i) {
#pragma GCC unroll 4
    for (int q = 0; q < P; ++q) acc[i][q] = _mm512_setzero_ps();
  }
  Index p = 0;
  for (; p + 8 <= k; p += 8) {
    __m512 bq[P];
#pragma GCC unroll 4
    for (int q = 0; q < P; ++q) {
      bq[q] =
          pair(_mm256_loadu_ps(b + 2 * q * ldb + p), _mm256_loadu_ps(b + (2 * q + 1) * ldb + p));
    }
#pragma GCC unroll 4
    for (int i = 0; i < MI; ++i) {
      const __m512 av = _mm512_broadcast_f32x8(_mm256_loadu_ps(a + i * lda + p));
#pragma GCC unroll 4
      for (int q = 0; q < P; ++q) acc[i][q] = _mm512_fmadd_ps(av, bq[q], acc[i][q]);
    }
  }
  if (p < k) {
    const __m256i mask = avx2::laneMask(k - p);
    __m512 bq[P];
#pragma GCC unroll 4
    for (int q = 0; q < P; ++q) {
      bq[q] = pair(_mm256_maskload_ps(b + 2 * q * ldb + p, mask),
                   _mm256_maskload_ps(b + (2 * q + 1) * ldb + p, mask));
    }
#pragma GCC unroll 4
    for (int i = 0; i < MI; ++i) {
      const __m512 av = _mm512_broadcast_f32x8(_mm256_maskload_ps(a + i * lda + p, mask));
#pragma GCC unroll 4
      for (int q = 0; q < P; ++q) acc[i][q] = _mm512_fmadd_ps(av, bq[q], acc[i][q]);
    }
  }
#pragma GCC unroll 8
  for (int j = 0; j < 2 * P; ++j) {
    const int q = j / 2, h = j % 2;
    storeDots<MI>(half(acc[0][q], h), half(acc[1][q], h), half(acc[2][q], h), half(acc[3][q], h),
                  c + j * ldc, relu_out ? relu_out + j * ldr : nullptr);
  }
}

// avx2's dotBand, eight columns at a time, then four; the last one to three columns as there.
template <int MI>
REACH_AVX512 void dotBand(Index n, Index k, const float* a, Index lda, const float* b, Index ldb,
                          float* c, Index ldc, const float* relu_out, Index ldr) {
  Index j = 0;
  for (; j + 8 <= n; j += 8) {
    dotTilePairs<MI, 4>(k, a, lda, b + j * ldb, ldb, c + j * ldc, ldc,
                        relu_out ? relu_out + j * ldr : nullptr, ldr);
  }
  if (j + 4 <= n) {
    dotTilePairs<MI, 2>(k, a, lda, b + j * ldb, ldb, c + j * ldc, ldc,
                        relu_out ? relu_out + j * ldr : nullptr, ldr);
    j += 4;
  }
  const float* r = relu_out ? relu_out + j * ldr : nullptr;
  const Index left = n - j;
  if (left == 3) avx2::dotTile<MI, 3>(k, a, lda, b + j * ldb, ldb, c + j * ldc, ldc, r, ldr);
  if (left == 2) avx2::dotTile<MI, 2>(k, a, lda, b + j * ldb, ldb, c + j * ldc, ldc, r, ldr);
  if (left == 1) avx2::dotTile<MI, 1>(k, a, lda, b + j * ldb, ldb, c + j * ldc, ldc, r, ldr);
}

struct WideDots {
  template <int MI>
  REACH_AVX512 static void band(Index n, Index k, const float* a, Index lda, const float* b,
                                Index ldb, float* c, Index ldc, const float* relu_out, Index ldr) {
    wide::dotBand<MI>(n, k, a, lda, b, ldb, c, ldc, relu_out, ldr);
  }
};

template <bool Masked>
REACH_AVX512 inline void adamLanes(const AdamConstants& c, __mmask16 mask, float* value,
                                   const float* grad, float* m, float* v) {
  const __m512 g = load16<Masked>(grad, mask);
  const __m512 mi = _mm512_fmadd_ps(_mm512_set1_ps(c.beta1), load16<Masked>(m, mask),
                                    _mm512_mul_ps(_mm512_set1_ps(1.0f - c.beta1), g));
  const __m512 vi =
      _mm512_fmadd_ps(_mm512_set1_ps(c.beta2), load16<Masked>(v, mask),
                      _mm512_mul_ps(_mm512_set1_ps(1.0f - c.beta2), _mm512_mul_ps(g, g)));
  const __m512 denom =
      _mm512_fmadd_ps(_mm512_sqrt_ps(vi), _mm512_set1_ps(c.inv_sqrt_c2), _mm512_set1_ps(c.eps));
  const __m512 x = load16<Masked>(value, mask);
  store16<Masked>(m, mask, mi);
  store16<Masked>(v, mask, vi);
  store16<Masked>(
      value, mask,
      _mm512_sub_ps(x, _mm512_div_ps(_mm512_mul_ps(_mm512_set1_ps(c.step), mi), denom)));
}

REACH_AVX512 void adamStep(Index n, float* value, const float* grad, float* m, float* v,
                           const AdamConstants& c) {
  Index i = 0;
  for (; i + 16 <= n; i += 16) adamLanes<false>(c, laneMask(16), value + i, grad + i, m + i, v + i);
  if (i < n) adamLanes<true>(c, laneMask(n - i), value + i, grad + i, m + i, v + i);
}

}  // namespace wide

}  // namespace

REACH_AVX2 void denseForward(Index m, Index n, Index k, const float* w, Index ldw, const float* b,
                             const float* x, Index ldx, float* y, Index ldy, bool relu) {
  if (simd::useWide())
    return outerProduct<wide::Wide, false>(m, n, k, w, ldw, x, ldx, y, ldy, {b, relu, false});
  outerProduct<Narrow, false>(m, n, k, w, ldw, x, ldx, y, ldy, {b, relu, false});
}

REACH_AVX2 void denseGradParams(Index m, Index n, Index k, const float* dy, Index lddy,
                                const float* x, Index ldx, float* dw, Index lddw, float* db) {
  if (simd::useWide()) {
    outerProduct<wide::Wide, true>(m, n, k, dy, lddy, x, ldx, dw, lddw, {nullptr, false, true});
  } else {
    outerProduct<Narrow, true>(m, n, k, dy, lddy, x, ldx, dw, lddw, {nullptr, false, true});
  }
  addRowSums(m, k, dy, lddy, db);
}

REACH_AVX2 void denseGradInput(Index m, Index n, Index k, const float* w, Index ldw,
                               const float* dy, Index lddy, float* dx, Index lddx,
                               const float* relu_out, Index ldr) {
  if (simd::useWide())
    return gradInput<wide::WideDots>(m, n, k, w, ldw, dy, lddy, dx, lddx, relu_out, ldr);
  gradInput<NarrowDots>(m, n, k, w, ldw, dy, lddy, dx, lddx, relu_out, ldr);
}

REACH_AVX2 void adamStep(Index n, float* value, const float* grad, float* m, float* v, float beta1,
                         float beta2, float step, float inv_sqrt_c2, float eps) {
  const AdamConstants c{beta1, beta2, step, inv_sqrt_c2, eps};
  if (simd::useWide()) return wide::adamStep(n, value, grad, m, v, c);
  Index i = 0;
  for (; i + 8 <= n; i += 8) adamLanes<false>(c, laneMask(8), value + i, grad + i, m + i, v + i);
  if (i < n) adamLanes<true>(c, laneMask(n - i), value + i, grad + i, m + i, v + i);
}

}  // namespace reach::nn::avx2

#else  // Not x86: simd::avx2Supported() is false, so these are never reached.
#include <cstdlib>

namespace reach::nn::avx2 {
void denseForward(Index, Index, Index, const float*, Index, const float*, const float*, Index,
                  float*, Index, bool) {
  std::abort();
}
void denseGradParams(Index, Index, Index, const float*, Index, const float*, Index, float*, Index,
                     float*) {
  std::abort();
}
void denseGradInput(Index, Index, Index, const float*, Index, const float*, Index, float*, Index,
                    const float*, Index) {
  std::abort();
}
void adamStep(Index, float*, const float*, float*, float*, float, float, float, float, float) {
  std::abort();
}
}  // namespace reach::nn::avx2
#endif
