// What image pipelines need from the server: frames without the target (their background),
// a cylinder lying on its side, and frames that come with a batch's resets.
#include <gtest/gtest.h>

#include <cmath>

#include "shared_server.h"

namespace reach::testing {
namespace {

int countBlue(const std::string& rgb) {
  int n = 0;
  for (std::size_t p = 0; p + 2 < rgb.size(); p += 3) {
    const auto r = static_cast<unsigned char>(rgb[p]);
    const auto g = static_cast<unsigned char>(rgb[p + 1]);
    const auto b = static_cast<unsigned char>(rgb[p + 2]);
    n += b > 60 && b > 2 * r && b > 2 * g;
  }
  return n;
}

// The blue pixels' extent along the image's rows and columns.
struct Extent {
  int rows = 0, cols = 0;
};
Extent blueExtent(const v1::CameraResponse& r) {
  int r0 = 1 << 20, r1 = -1, c0 = 1 << 20, c1 = -1;
  for (unsigned row = 0; row < r.height(); ++row) {
    for (unsigned col = 0; col < r.width(); ++col) {
      const std::size_t p = 3 * (row * r.width() + col);
      if (countBlue(r.rgb().substr(p, 3)) == 0) continue;
      r0 = std::min(r0, static_cast<int>(row));
      r1 = std::max(r1, static_cast<int>(row));
      c0 = std::min(c0, static_cast<int>(col));
      c1 = std::max(c1, static_cast<int>(col));
    }
  }
  return {r1 - r0 + 1, c1 - c0 + 1};
}

class TargetViewsTest : public SharedServerTest {
 protected:
  // false: the server cannot render here (the test skips).
  bool shoot(const v1::CameraRequest& req, v1::CameraResponse* resp) {
    const grpc::Status st = client().stub().Camera(Client::context(60).get(), req, resp);
    if (st.error_code() == grpc::StatusCode::FAILED_PRECONDITION) return false;
    require("Camera", st);
    return true;
  }
  v1::Observation resetWith(const std::string& id, v1::CylinderPlacement placement,
                            std::uint64_t seed) {
    v1::ResetRequest req;
    req.set_session_id(id);
    req.set_placement(placement);
    req.set_seed(seed);
    v1::ResetResponse resp;
    require("Reset", client().stub().Reset(Client::context().get(), req, &resp));
    return resp.observation();
  }
};

TEST_F(TargetViewsTest, HideTargetLeavesTheCylinderOutAndTheRestAsItWas) {
  const std::string id = client().create(3);
  client().resetAt(id, 0.3, -0.2);
  v1::CameraRequest req;
  req.set_session_id(id);
  v1::CameraResponse with, without;
  if (!shoot(req, &with)) GTEST_SKIP() << "no renderer";
  req.set_hide_target(true);
  ASSERT_TRUE(shoot(req, &without));
  EXPECT_GT(countBlue(with.rgb()), 20);
  EXPECT_EQ(countBlue(without.rgb()), 0);
  int differing = 0;
  for (std::size_t p = 0; p < with.rgb().size(); p += 3) {
    differing += with.rgb().compare(p, 3, without.rgb(), p, 3) != 0;
  }
  EXPECT_EQ(differing, countBlue(with.rgb())) << "only the cylinder's pixels may change";
  // The session was not changed: the next frame with the target is the first one again.
  req.set_hide_target(false);
  v1::CameraResponse again;
  ASSERT_TRUE(shoot(req, &again));
  EXPECT_EQ(again.rgb(), with.rgb());
  client().close(id);
}

TEST_F(TargetViewsTest, OnSideCylinderLiesOneRadiusAboveTheTableWithASeededYaw) {
  const v1::Spec spec = client().spec();
  const std::string id = client().create(5);
  const v1::Observation upright = resetWith(id, v1::CYLINDER_PLACEMENT_UPRIGHT, 42);
  const v1::Observation lying = resetWith(id, v1::CYLINDER_PLACEMENT_ON_SIDE, 42);
  // Same seed, same spot: only the height and the pose differ.
  EXPECT_DOUBLE_EQ(lying.target().x(), upright.target().x());
  EXPECT_DOUBLE_EQ(lying.target().y(), upright.target().y());
  EXPECT_NEAR(upright.target().z(), spec.table().target_z(), 1e-12);
  EXPECT_NEAR(lying.target().z(), spec.table().surface_z() + spec.table().cylinder_radius(), 1e-12);
  EXPECT_TRUE(lying.contacts().cylinder_toppled());
  EXPECT_FALSE(upright.contacts().cylinder_toppled());
  EXPECT_NEAR(upright.cylinder_axis().z(), 1.0, 1e-12);
  EXPECT_NEAR(lying.cylinder_axis().z(), 0.0, 1e-12);
  EXPECT_NEAR(std::hypot(lying.cylinder_axis().x(), lying.cylinder_axis().y()), 1.0, 1e-12);

  v1::CameraRequest req;
  req.set_session_id(id);
  v1::CameraResponse lying_frame, upright_frame;
  if (!shoot(req, &lying_frame)) GTEST_SKIP() << "no renderer";
  resetWith(id, v1::CYLINDER_PLACEMENT_UPRIGHT, 42);
  ASSERT_TRUE(shoot(req, &upright_frame));
  // Seen from above, a lying cylinder (0.115 m x 0.055 m) covers more table than a standing
  // one (a 0.055 m disc) and is longer than it is wide, whatever its yaw.
  EXPECT_GT(countBlue(lying_frame.rgb()), countBlue(upright_frame.rgb()) * 3 / 2);
  const Extent e = blueExtent(lying_frame);
  EXPECT_GT(std::max(e.rows, e.cols), 10);

  // The yaw comes from the reset seed: the same seed draws the same frame.
  resetWith(id, v1::CYLINDER_PLACEMENT_ON_SIDE, 42);
  v1::CameraResponse again;
  ASSERT_TRUE(shoot(req, &again));
  EXPECT_EQ(again.rgb(), lying_frame.rgb());
  client().close(id);
}

TEST_F(TargetViewsTest, PhysicalCylinderOnItsSideStaysWhereItWasLaid) {
  v1::SessionOptions options;
  options.set_physical_cylinder(true);
  const std::string id = client().create(6, options);
  const v1::Observation lying = resetWith(id, v1::CYLINDER_PLACEMENT_ON_SIDE, 7);
  // The arm stays at q = 0, far from the cylinder: it must not roll or sink.
  const v1::StepResult step = client().execute(id, std::vector<double>(6, 0.0));
  const v1::Observation& after = step.observation();
  EXPECT_NEAR(after.cylinder().x(), lying.cylinder().x(), 2e-3);
  EXPECT_NEAR(after.cylinder().y(), lying.cylinder().y(), 2e-3);
  EXPECT_NEAR(after.cylinder().z(), lying.cylinder().z(), 2e-3);
  EXPECT_TRUE(after.contacts().cylinder_toppled());
  client().close(id);
}

TEST_F(TargetViewsTest, BatchItemsReturnTheFrameOfTheirNewEpisode) {
  const std::string a = client().create(8), b = client().create(9);
  client().reset(a);
  client().reset(b);
  v1::BatchStepRequest req;
  for (const auto& id : {a, b}) {
    v1::BatchItem* item = req.add_items();
    item->set_session_id(id);
    item->set_execute(true);
    for (int j = 0; j < 6; ++j) item->mutable_execute_request()->add_joint_targets(0.1);
    item->set_reset_after(true);
    item->mutable_reset_after_request()->set_seed(id == a ? 11 : 12);
    item->mutable_camera();  // default view
  }
  v1::BatchStepResponse resp;
  const grpc::Status st = client().stub().BatchStep(Client::context(60).get(), req, &resp);
  if (st.error_code() == grpc::StatusCode::FAILED_PRECONDITION) GTEST_SKIP() << st.error_message();
  require("BatchStep", st);
  ASSERT_EQ(resp.results_size(), 2);
  for (int i = 0; i < 2; ++i) {
    const v1::BatchItemResult& r = resp.results(i);
    ASSERT_TRUE(r.has_camera());
    EXPECT_EQ(r.camera().rgb().size(), 120u * 120u * 3u);
    // The frame shows the new episode: the same as a Camera call now, arm back at q = 0.
    v1::CameraRequest cam;
    cam.set_session_id(r.session_id());
    v1::CameraResponse now;
    ASSERT_TRUE(shoot(cam, &now));
    EXPECT_EQ(now.rgb(), r.camera().rgb());
    EXPECT_EQ(r.camera().camera_rotation_size(), 9);
  }
  // An item may only render.
  v1::BatchStepRequest only;
  v1::BatchItem* item = only.add_items();
  item->set_session_id(a);
  item->mutable_camera()->set_hide_target(true);
  v1::BatchStepResponse only_resp;
  require("BatchStep", client().stub().BatchStep(Client::context(60).get(), only, &only_resp));
  EXPECT_EQ(countBlue(only_resp.results(0).camera().rgb()), 0);
  EXPECT_FALSE(only_resp.results(0).has_step());
  client().close(a);
  client().close(b);
}

TEST_F(TargetViewsTest, BadFramesInABatchFailItBeforeAnyItemRuns) {
  const std::string a = client().create(10);
  const v1::Observation before = client().reset(a);
  v1::BatchStepRequest req;
  v1::BatchItem* item = req.add_items();
  item->set_session_id(a);
  item->set_reset(true);
  item->mutable_camera()->set_width(5000);
  v1::BatchStepResponse resp;
  grpc::Status st = client().stub().BatchStep(Client::context().get(), req, &resp);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(st.error_message().find("items[0].camera"), std::string::npos) << st.error_message();
  EXPECT_DOUBLE_EQ(client().observe(a).target().x(), before.target().x());

  item->mutable_camera()->set_width(0);
  item->mutable_reset_request()->set_placement(static_cast<v1::CylinderPlacement>(7));
  st = client().stub().BatchStep(Client::context().get(), req, &resp);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(st.error_message().find("items[0].reset_request.placement"), std::string::npos)
      << st.error_message();
  EXPECT_DOUBLE_EQ(client().observe(a).target().x(), before.target().x());

  // Frames that together would not fit one reply: refused as a whole.
  std::vector<std::string> ids;
  v1::BatchStepRequest big;
  for (int i = 0; i < 16; ++i) {
    ids.push_back(client().create(100 + i));
    v1::BatchItem* it = big.add_items();
    it->set_session_id(ids.back());
    it->set_reset(true);
    it->mutable_camera()->set_width(1024);
    it->mutable_camera()->set_height(1024);
  }
  st = client().stub().BatchStep(Client::context().get(), big, &resp);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(st.error_message().find("split the batch"), std::string::npos) << st.error_message();
  for (const auto& id : ids) {
    v1::ObserveRequest o;
    o.set_session_id(id);
    v1::ObserveResponse r;
    EXPECT_TRUE(client().stub().Observe(Client::context().get(), o, &r).ok());
    EXPECT_FALSE(r.observation().has_target() && r.observation().target().z() != 0.0)
        << "a refused batch reset a session";
    client().close(id);
  }
  client().close(a);
}

}  // namespace
}  // namespace reach::testing
