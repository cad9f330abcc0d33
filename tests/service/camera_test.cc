// Camera images over gRPC: formats, intrinsics and pose, depth, and that the blue cylinder
// appears where the camera maths projects the target.
#include "reach/common/camera.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "reach/render/png_codec.h"
#include "shared_server.h"

namespace reach::testing {
namespace {

class CameraRpcTest : public SharedServerTest {
 protected:
  // Skips (rather than fails) only where the server reports that it cannot render at all.
  grpc::Status shoot(const v1::CameraRequest& req, v1::CameraResponse* resp) {
    const grpc::Status st = client().stub().Camera(Client::context(60).get(), req, resp);
    return st;
  }
};

CameraParams defaults(const v1::Spec& spec) {
  CameraParams p;
  p.width = static_cast<int>(spec.camera().width());
  p.height = static_cast<int>(spec.camera().height());
  p.fov_y = spec.camera().fov_y_rad();
  p.eye = {spec.camera().eye().x(), spec.camera().eye().y(), spec.camera().eye().z()};
  p.look_at = {spec.camera().look_at().x(), spec.camera().look_at().y(),
               spec.camera().look_at().z()};
  p.up = {spec.camera().up().x(), spec.camera().up().y(), spec.camera().up().z()};
  return p;
}

Eigen::Isometry3d poseOf(const v1::CameraResponse& r) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 9; ++i) t.linear()(i / 3, i % 3) = r.camera_rotation(i);
  t.translation() =
      Eigen::Vector3d(r.camera_position().x(), r.camera_position().y(), r.camera_position().z());
  return t;
}

bool isBlue(const std::string& rgb, std::size_t pixel) {
  const auto r = static_cast<unsigned char>(rgb[3 * pixel]);
  const auto g = static_cast<unsigned char>(rgb[3 * pixel + 1]);
  const auto b = static_cast<unsigned char>(rgb[3 * pixel + 2]);
  return b > 60 && b > 2 * r && b > 2 * g;
}

float depthAt(const v1::CameraResponse& r, int col, int row) {
  float d = 0;
  std::memcpy(&d, r.depth().data() + 4 * (static_cast<std::size_t>(row) * r.width() + col), 4);
  return d;
}

TEST_F(CameraRpcTest, RawAndPngCarryTheSameImageWithIntrinsicsAndPose) {
  const v1::Spec spec = client().spec();
  const std::string id = client().create(1);
  client().resetAt(id, 0.3, -0.2);
  v1::CameraRequest req;
  req.set_session_id(id);
  v1::CameraResponse raw;
  const grpc::Status st = shoot(req, &raw);
  if (st.error_code() == grpc::StatusCode::FAILED_PRECONDITION) GTEST_SKIP() << st.error_message();
  ASSERT_TRUE(st.ok()) << st.error_message();
  EXPECT_EQ(raw.width(), 120u);
  EXPECT_EQ(raw.height(), 120u);
  EXPECT_EQ(raw.encoding(), v1::IMAGE_ENCODING_RAW_RGB8);
  ASSERT_EQ(raw.rgb().size(), 120u * 120u * 3u);
  EXPECT_TRUE(raw.depth().empty());

  const CameraParams p = defaults(spec);
  const Intrinsics k = intrinsicsFor(p);
  EXPECT_DOUBLE_EQ(raw.intrinsics().fx(), k.fx);
  EXPECT_DOUBLE_EQ(raw.intrinsics().fy(), k.fy);
  EXPECT_DOUBLE_EQ(raw.intrinsics().cx(), 60.0);
  EXPECT_DOUBLE_EQ(raw.intrinsics().cy(), 60.0);
  ASSERT_EQ(raw.camera_rotation_size(), 9);
  EXPECT_TRUE(poseOf(raw).isApprox(worldFromCamera(p), 1e-12));

  req.set_encoding(v1::IMAGE_ENCODING_PNG);
  v1::CameraResponse png;
  ASSERT_TRUE(shoot(req, &png).ok());
  EXPECT_EQ(png.encoding(), v1::IMAGE_ENCODING_PNG);
  ASSERT_GT(png.rgb().size(), 8u);
  EXPECT_EQ(png.rgb().substr(1, 3), "PNG");
  const render::Image decoded = render::decodePng(png.rgb());
  EXPECT_EQ(decoded.width, 120);
  EXPECT_EQ(decoded.height, 120);
  EXPECT_EQ(std::string(decoded.rgb.begin(), decoded.rgb.end()), raw.rgb());
  client().close(id);
}

TEST_F(CameraRpcTest, CylinderBlobLiesOnTheProjectedTarget) {
  const std::string id = client().create(1);
  for (auto [x, y] : {std::pair{0.3, -0.2}, {-0.3, -0.3}, {0.25, 0.2}, {-0.35, 0.05}}) {
    SCOPED_TRACE(::testing::Message() << "target " << x << ", " << y);
    const v1::Observation obs = client().resetAt(id, x, y);  // the arm stands at q = 0
    v1::CameraRequest req;
    req.set_session_id(id);
    v1::CameraResponse r;
    const grpc::Status st = shoot(req, &r);
    if (st.error_code() == grpc::StatusCode::FAILED_PRECONDITION)
      GTEST_SKIP() << st.error_message();
    ASSERT_TRUE(st.ok()) << st.error_message();
    double su = 0, sv = 0;
    int n = 0;
    for (unsigned row = 0; row < r.height(); ++row) {
      for (unsigned col = 0; col < r.width(); ++col) {
        if (!isBlue(r.rgb(), row * r.width() + col)) continue;
        su += col + 0.5;
        sv += row + 0.5;
        ++n;
      }
    }
    ASSERT_GT(n, 10) << "no blue cylinder in the image";
    const Intrinsics k{r.intrinsics().fx(), r.intrinsics().fy(), r.intrinsics().cx(),
                       r.intrinsics().cy()};
    const auto uv = project(k, poseOf(r), {obs.target().x(), obs.target().y(), obs.target().z()});
    ASSERT_TRUE(uv.has_value());
    EXPECT_NEAR(su / n, uv->x(), 2.0);
    EXPECT_NEAR(sv / n, uv->y(), 2.0);
  }
  client().close(id);
}

TEST_F(CameraRpcTest, DepthIsMetricAlongTheOpticalAxis) {
  const v1::Spec spec = client().spec();
  const std::string id = client().create(1);
  const v1::Observation obs = client().resetAt(id, 0.3, -0.2);
  v1::CameraRequest req;
  req.set_session_id(id);
  req.set_depth(true);
  req.set_width(160);
  req.set_height(120);
  v1::CameraResponse r;
  const grpc::Status st = shoot(req, &r);
  if (st.error_code() == grpc::StatusCode::FAILED_PRECONDITION) GTEST_SKIP() << st.error_message();
  ASSERT_TRUE(st.ok()) << st.error_message();
  EXPECT_EQ(r.width(), 160u);
  ASSERT_EQ(r.depth().size(), 160u * 120u * 4u);
  EXPECT_EQ(r.rgb().size(), 160u * 120u * 3u);
  // Straight down onto the table top the depth is the height difference. Pixel (140, 20) sees
  // the table about 0.5 m off the image centre, away from the arm and the target.
  const double table_depth = spec.camera().eye().z() - spec.table().surface_z();
  EXPECT_NEAR(depthAt(r, 140, 20), table_depth, 0.01);
  // Beyond the table's edge there is nothing: +inf.
  EXPECT_TRUE(std::isinf(depthAt(r, 0, 0)));
  const auto uv = project(intrinsicsFor([&] {
                            CameraParams p = defaults(spec);
                            p.width = 160;
                            return p;
                          }()),
                          poseOf(r),
                          {obs.target().x(), obs.target().y(),
                           obs.target().z() + 0.5 * spec.table().cylinder_length()});
  ASSERT_TRUE(uv.has_value());
  const double top_depth =
      spec.camera().eye().z() - obs.target().z() - 0.5 * spec.table().cylinder_length();
  EXPECT_NEAR(depthAt(r, static_cast<int>(uv->x()), static_cast<int>(uv->y())), top_depth, 0.01);
  client().close(id);
}

TEST_F(CameraRpcTest, CustomPoseIsHonoured) {
  const std::string id = client().create(1);
  client().reset(id);
  v1::CameraRequest req;
  req.set_session_id(id);
  req.set_custom_pose(true);
  req.mutable_eye()->set_y(-1.5);
  req.mutable_eye()->set_z(3.0);
  req.mutable_look_at()->set_z(1.0);
  req.mutable_up()->set_z(1.0);
  req.set_width(64);
  req.set_height(48);
  req.set_fov_y_rad(1.0);
  v1::CameraResponse r;
  const grpc::Status st = shoot(req, &r);
  if (st.error_code() == grpc::StatusCode::FAILED_PRECONDITION) GTEST_SKIP() << st.error_message();
  ASSERT_TRUE(st.ok()) << st.error_message();
  EXPECT_EQ(r.rgb().size(), 64u * 48u * 3u);
  CameraParams p;
  p.width = 64;
  p.height = 48;
  p.fov_y = 1.0;
  p.eye = {0, -1.5, 3};
  p.look_at = {0, 0, 1};
  p.up = {0, 0, 1};
  EXPECT_TRUE(poseOf(r).isApprox(worldFromCamera(p), 1e-12));
  EXPECT_DOUBLE_EQ(r.intrinsics().fy(), intrinsicsFor(p).fy);
  client().close(id);
}

// Without EGL: asked for OpenGL, the server still serves everything else and Camera says why
// it cannot render; by default it draws the frame on the CPU instead.
TEST(CameraWithoutEglTest, OpenGlFailsWithTheReasonAndAutoFallsBackToTheCpu) {
  // glvnd finds no EGL vendor library, as on a machine without Mesa or a GPU driver.
  const std::vector<std::string> no_egl = {"__EGL_VENDOR_LIBRARY_FILENAMES=/nonexistent/egl.json"};
  {
    ServerProcess server({"--renderer", "opengl"}, defaultServerBinary(), no_egl);
    Client client(server.address());
    const std::string id = client.create(1);
    client.reset(id);
    v1::CameraRequest req;
    req.set_session_id(id);
    v1::CameraResponse resp;
    const grpc::Status st = client.stub().Camera(Client::context(60).get(), req, &resp);
    EXPECT_EQ(st.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
    EXPECT_NE(st.error_message().find("EGL"), std::string::npos) << st.error_message();
    EXPECT_EQ(client.execute(id, kZero).observation().episode_step(), 1u);
    EXPECT_EQ(client.spec().joints_size(), 6);
  }
  ServerProcess server({}, defaultServerBinary(), no_egl);
  Client client(server.address());
  const std::string id = client.create(1);
  client.resetAt(id, 0.3, -0.2);
  v1::CameraRequest req;
  req.set_session_id(id);
  v1::CameraResponse resp;
  require("Camera", client.stub().Camera(Client::context(60).get(), req, &resp));
  int blue = 0;
  for (std::size_t p = 0; p < resp.rgb().size() / 3; ++p) blue += isBlue(resp.rgb(), p);
  EXPECT_GT(blue, 20) << "the CPU's frame shows the target";
}

}  // namespace
}  // namespace reach::testing
