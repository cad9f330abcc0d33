#pragma once
// The camera sensor's model, applied to a rendered frame after the renderer: Gaussian blur (the
// optics), Gaussian read noise plus shot noise (the sensor), then JPEG artefacts (the link), in
// that order. Everything in the per-frame path is integer arithmetic on fixed-point values, so
// the same (params, seed, image) gives the same bytes whatever the compiler's floating-point
// contraction or vector width; JPEG's bytes are libjpeg-turbo's (its integer DCT, which its SIMD
// and C paths compute identically).
#include <cstdint>

#include "reach/render/image.h"
#include "reach/sim/view_conditions.h"

namespace reach::render {

// Throws std::invalid_argument naming the field and its range unless each field is finite and
// blur_sigma_px in [0, 5], noise_sigma in [0, 64], shot_noise in [0, 4], jpeg_quality in [0, 100].
void validateSensor(const sim::SensorParams& p);

// Validates p, then applies it to image in place; with all effects off the image is untouched.
// The noise draws come from one stream derived from seed, one standard normal per channel value
// in row-major order, R, G, B: read and shot noise are independent Gaussians, so their sum is drawn
// as one normal of variance noise_sigma^2 + shot_noise * level. Throws std::invalid_argument for
// an rgb buffer that does not hold width * height pixels, std::runtime_error if libjpeg fails
// (the image's contents are then unspecified). Scratch buffers are this thread's and are reused:
// no allocation per frame once a size has been seen, apart from libjpeg's own per-image pool.
void applySensor(const sim::SensorParams& p, std::uint64_t seed, Image& image);

}  // namespace reach::render
