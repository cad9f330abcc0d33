#pragma once
// How a scene is seen: the light that falls on it and the sensor that takes the picture. Plain
// values shared by the simulation core (which draws them from a session's seed, appearance.h)
// and the renderers (which apply them); the defaults are the fixed look of every frame before
// appearance randomisation existed, and reproduce those frames bit for bit.
#include <Eigen/Core>
#include <cstdint>

namespace reach::sim {

// One directional light plus ambient. Per pixel, with albedo a (the shape's colour times its
// texture), unit normal n, unit direction to the light l, unit direction to the eye v,
// h = normalize(l + v), lambert = max(n.l, 0) and s = 0 in shadow else 1:
//   rgb = a * colour * (ambient + intensity * (1 - ambient) * lambert * s)
//       + specular * intensity * colour * max(n.h, 0)^shininess * s   (only where lambert > 0)
struct Lighting {
  Eigen::Vector3f direction{0.25f, 0.15f, 1.0f};  // towards the light (world); need not be unit
  Eigen::Vector3f colour{1.0f, 1.0f, 1.0f};       // per-channel gain of the light
  float intensity = 1.0f;
  float ambient = 0.35f;
  float specular = 0.0f;
  float shininess = 32.0f;
  bool shadows = false;  // shapes shadow each other and the table along -direction
  Eigen::Vector3f background{0.6f, 0.6f, 0.6f};  // where nothing is hit
};

// What the camera's sensor adds after rendering, in this order: blur, noise, JPEG. The
// noise's draws come from a per-frame seed, so the same seed gives the same frame.
struct SensorParams {
  float blur_sigma_px = 0.0f;  // Gaussian blur; 0: none
  float noise_sigma = 0.0f;    // Gaussian read noise, standard deviation in 8-bit levels
  float shot_noise = 0.0f;     // photon noise: variance shot_noise * level (8-bit levels)
  int jpeg_quality = 0;        // 1..100: encode and decode as JPEG at this quality; 0: none
  bool any() const {
    return blur_sigma_px > 0.0f || noise_sigma > 0.0f || shot_noise > 0.0f || jpeg_quality > 0;
  }
};

}  // namespace reach::sim
