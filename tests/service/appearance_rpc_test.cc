// Appearance over gRPC: the same seed gives the same frame, presets change what the camera
// sees and report the draw and the camera that took the frame (or the nominal one when the
// session hides it), CreateSession echoes the ranges in force, bad ranges are refused with
// what to fix, and preset none leaves frames exactly as they were.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "shared_server.h"

namespace reach::testing {
namespace {

class AppearanceRpcTest : public SharedServerTest {
 protected:
  std::string create(std::uint64_t seed, v1::AppearancePreset preset, bool hide = false) {
    v1::SessionOptions o;
    o.mutable_appearance()->set_preset(preset);
    o.mutable_appearance()->set_hide_camera_perturbation(hide);
    return client().create(seed, o);
  }
  v1::CameraResponse frame(const std::string& id, bool ideal = false) {
    v1::CameraRequest req;
    req.set_session_id(id);
    req.set_ideal(ideal);
    v1::CameraResponse resp;
    require("Camera", client().stub().Camera(Client::context(60).get(), req, &resp));
    return resp;
  }
  grpc::Status createWith(const v1::SessionOptions& o, v1::CreateSessionResponse* resp) {
    v1::CreateSessionRequest req;
    req.set_seed(1);
    *req.mutable_options() = o;
    return client().stub().CreateSession(Client::context().get(), req, resp);
  }
};

int differingBytes(const std::string& a, const std::string& b) {
  int n = 0;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i) n += a[i] != b[i];
  return n;
}

TEST_F(AppearanceRpcTest, TheSameSeedGivesTheSameFrames) {
  for (auto preset : {v1::APPEARANCE_PRESET_MILD, v1::APPEARANCE_PRESET_STRONG}) {
    const std::string a = create(21, preset), b = create(21, preset), c = create(22, preset);
    client().reset(a);
    client().reset(b);
    client().reset(c);
    const v1::CameraResponse fa = frame(a), fb = frame(b), fc = frame(c);
    EXPECT_EQ(fa.rgb(), fb.rgb());
    EXPECT_EQ(fa.appearance().noise_seed(), fb.appearance().noise_seed());
    EXPECT_GT(differingBytes(fa.rgb(), fc.rgb()), 1000);
    // The next frame of the episode has new noise (a sensor), the same scene.
    const v1::CameraResponse again = frame(a);
    EXPECT_NE(again.appearance().noise_seed(), fa.appearance().noise_seed());
    EXPECT_EQ(again.appearance().light_intensity(), fa.appearance().light_intensity());
    for (const auto& id : {a, b, c}) client().close(id);
  }
}

TEST_F(AppearanceRpcTest, PresetNoneIsTheFrameWithoutAppearance) {
  const std::string plain = client().create(5);
  const std::string none = create(5, v1::APPEARANCE_PRESET_NONE);
  client().reset(plain);
  client().reset(none);
  const v1::CameraResponse a = frame(plain), b = frame(none);
  EXPECT_EQ(a.rgb(), b.rgb());
  EXPECT_FALSE(b.has_appearance());
}

TEST_F(AppearanceRpcTest, StrongReportsItsDrawAndTheCameraThatTookTheFrame) {
  const std::string plain = client().create(8);
  const std::string strong = create(8, v1::APPEARANCE_PRESET_STRONG);
  const std::string hidden = create(8, v1::APPEARANCE_PRESET_STRONG, /*hide=*/true);
  const v1::Observation o1 = client().reset(plain);
  const v1::Observation o2 = client().reset(strong);
  client().reset(hidden);
  EXPECT_EQ(o1.target().x(), o2.target().x());  // the same targets
  const v1::CameraResponse p = frame(plain), s = frame(strong), h = frame(hidden);
  ASSERT_TRUE(s.has_appearance());
  const v1::AppearanceDraw& d = s.appearance();
  EXPECT_TRUE(d.shadows());
  EXPECT_GE(d.clutter_size(), 2);
  EXPECT_LE(d.clutter_size(), 5);
  EXPECT_GE(d.jpeg_quality(), 70u);
  EXPECT_TRUE(d.has_camera_shift_m());
  const double shift = std::hypot(s.camera_position().x() - p.camera_position().x(),
                                  s.camera_position().y() - p.camera_position().y(),
                                  s.camera_position().z() - p.camera_position().z());
  EXPECT_GT(shift, 0.0);
  EXPECT_LE(shift, std::sqrt(3.0) * 0.02 + 1e-9);
  EXPECT_NEAR(s.camera_position().x() - p.camera_position().x(), d.camera_shift_m().x(), 1e-9);
  EXPECT_NEAR(s.intrinsics().fy() / p.intrinsics().fy(), d.camera_focal_scale(), 1e-9);
  // Hidden: the same camera takes the frame, the nominal one is reported.
  EXPECT_EQ(h.camera_position().x(), p.camera_position().x());
  EXPECT_EQ(h.intrinsics().fy(), p.intrinsics().fy());
  EXPECT_FALSE(h.appearance().has_camera_shift_m());
  EXPECT_EQ(frame(hidden, true).rgb(), frame(strong, true).rgb());  // same scene and camera
  EXPECT_GT(differingBytes(p.rgb(), s.rgb()), 10000);
}

TEST_F(AppearanceRpcTest, IdealFramesLeaveOutTheSensor) {
  const std::string id = create(3, v1::APPEARANCE_PRESET_STRONG);
  client().reset(id);
  const v1::CameraResponse a = frame(id, true), b = frame(id, true), noisy = frame(id);
  EXPECT_EQ(a.rgb(), b.rgb());  // no noise: the same picture twice
  EXPECT_NE(a.rgb(), noisy.rgb());
}

TEST_F(AppearanceRpcTest, CreateSessionEchoesTheRangesInForce) {
  v1::SessionOptions o;
  o.mutable_appearance()->set_preset(v1::APPEARANCE_PRESET_MILD);
  o.mutable_appearance()->mutable_overrides()->mutable_noise_sigma()->set_max(7.5);
  o.mutable_appearance()->mutable_overrides()->mutable_noise_sigma()->set_min(7.5);
  v1::CreateSessionResponse resp;
  ASSERT_TRUE(createWith(o, &resp).ok());
  const v1::AppearanceRanges& r = resp.options().appearance().overrides();
  EXPECT_EQ(r.noise_sigma().min(), 7.5);
  EXPECT_EQ(r.light_tilt_deg().max(), 15.0);  // mild's
  EXPECT_FALSE(r.shadows());
  client().close(resp.session_id());
}

TEST_F(AppearanceRpcTest, BadRangesAreRefusedWithWhatToFix) {
  const auto refused = [&](const v1::SessionOptions& o) {
    v1::CreateSessionResponse resp;
    const grpc::Status st = createWith(o, &resp);
    EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    return st.error_message();
  };
  v1::SessionOptions o;
  o.mutable_appearance()->mutable_overrides()->mutable_light_intensity()->set_min(2);
  o.mutable_appearance()->mutable_overrides()->mutable_light_intensity()->set_max(1);
  EXPECT_NE(refused(o).find("options.appearance.overrides.light_intensity: min 2 is above max 1"),
            std::string::npos)
      << refused(o);
  o.Clear();
  o.mutable_appearance()->mutable_overrides()->mutable_jpeg_quality()->set_max(std::nan(""));
  EXPECT_NE(refused(o).find("jpeg_quality must be finite"), std::string::npos) << refused(o);
  o.Clear();
  o.mutable_appearance()->set_preset(static_cast<v1::AppearancePreset>(9));
  EXPECT_NE(refused(o).find("options.appearance.preset 9 is not an AppearancePreset"),
            std::string::npos);
  o.Clear();
  o.mutable_appearance()->mutable_overrides()->mutable_camera_tilt_deg()->set_max(45);
  EXPECT_NE(refused(o).find("must lie within [-10, 10]"), std::string::npos) << refused(o);
  // The server still answers.
  EXPECT_FALSE(client().spec().robot_name().empty());
}

// The CPU rasteriser (the fallback without EGL) takes the same frame: the same draw and noise,
// pixels within rounding of the OpenGL ones (JPEG spreads a level's difference over its block).
TEST_F(AppearanceRpcTest, TheCpuRendererTakesTheSameFrame) {
  ServerProcess cpu_server({"--renderer", "cpu"});
  Client cpu(cpu_server.address());
  for (auto preset : {v1::APPEARANCE_PRESET_MILD, v1::APPEARANCE_PRESET_STRONG}) {
    v1::SessionOptions o;
    o.mutable_appearance()->set_preset(preset);
    const std::string gl_id = client().create(31, o), cpu_id = cpu.create(31, o);
    client().reset(gl_id);
    cpu.reset(cpu_id);
    v1::CameraRequest req;
    v1::CameraResponse a, b;
    req.set_session_id(gl_id);
    require("Camera", client().stub().Camera(Client::context(60).get(), req, &a));
    req.set_session_id(cpu_id);
    require("Camera", cpu.stub().Camera(Client::context(60).get(), req, &b));
    EXPECT_EQ(a.appearance().noise_seed(), b.appearance().noise_seed());
    ASSERT_EQ(a.rgb().size(), b.rgb().size());
    double sum = 0;
    int far = 0;
    for (std::size_t i = 0; i < a.rgb().size(); ++i) {
      const int d =
          std::abs(static_cast<unsigned char>(a.rgb()[i]) - static_cast<unsigned char>(b.rgb()[i]));
      sum += d;
      far += d > 8;
    }
    const double mean = sum / static_cast<double>(a.rgb().size());
    EXPECT_LT(mean, 0.5) << "preset " << preset;
    EXPECT_LT(far, static_cast<int>(a.rgb().size() / 100)) << "preset " << preset;
    std::printf("preset %d: mean |GL - CPU| %.3f levels, %d of %zu values off by > 8\n", preset,
                mean, far, a.rgb().size());
  }
}

}  // namespace
}  // namespace reach::testing
