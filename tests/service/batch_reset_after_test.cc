// Seeded resets and BatchItem.reset_after: a finished episode's step and the next
// episode's first observation in one call, validated up front like every batch.
#include <gtest/gtest.h>

#include <vector>

#include "shared_server.h"

namespace reach::testing {
namespace {

class BatchResetAfterTest : public SharedServerTest {};

const std::vector<double> kPose{0.4, -0.3, 0.2, 0.0, 0.3, 0.0};

v1::Observation seededReset(Client& c, const std::string& id, std::uint64_t seed) {
  v1::ResetRequest req;
  req.set_session_id(id);
  req.set_seed(seed);
  v1::ResetResponse resp;
  require("Reset", c.stub().Reset(Client::context().get(), req, &resp));
  return resp.observation();
}

v1::BatchItem stepThenReset(const std::string& id, std::uint64_t seed) {
  v1::BatchItem item;
  item.set_session_id(id);
  item.set_execute(true);
  for (double q : kPose) item.mutable_execute_request()->add_joint_targets(q);
  item.set_reset_after(true);
  item.mutable_reset_after_request()->set_seed(seed);
  return item;
}

std::vector<double> flat(const v1::Observation& o) { return {o.flat().begin(), o.flat().end()}; }

TEST_F(BatchResetAfterTest, SeededResetGivesTheSameTargetWhateverTheSession) {
  const std::string a = client().create(101);
  const std::string b = client().create(202);
  client().reset(b);
  client().execute(b, kPose);
  client().reset(b);
  const v1::Observation oa = seededReset(client(), a, 77);
  const v1::Observation ob = seededReset(client(), b, 77);
  EXPECT_EQ(flat(oa), flat(ob));
  EXPECT_NE(seededReset(client(), a, 78).target().x(), oa.target().x());
  client().close(a);
  client().close(b);
}

TEST_F(BatchResetAfterTest, ResetAfterReturnsTheOldStepAndTheNewEpisode) {
  const std::string batched = client().create(5);
  const std::string single = client().create(5);
  seededReset(client(), batched, 1);
  const v1::Observation first = seededReset(client(), single, 1);
  const v1::StepResult expected_step = client().execute(single, kPose);
  const v1::Observation expected_reset = seededReset(client(), single, 2);

  v1::BatchStepRequest req;
  *req.add_items() = stepThenReset(batched, 2);
  v1::BatchStepResponse resp;
  ASSERT_TRUE(client().stub().BatchStep(Client::context().get(), req, &resp).ok());
  ASSERT_EQ(resp.results_size(), 1);
  const v1::BatchItemResult& r = resp.results(0);
  // The step belongs to the old episode (its target), the reset observation to the new one.
  EXPECT_EQ(flat(r.step().observation()), flat(expected_step.observation()));
  EXPECT_DOUBLE_EQ(r.step().distance(), expected_step.distance());
  EXPECT_EQ(r.step().observation().target().x(), first.target().x());
  EXPECT_EQ(flat(r.reset_observation()), flat(expected_reset));
  EXPECT_EQ(r.reset_observation().episode_step(), 0u);
  EXPECT_NE(r.reset_observation().target().x(), first.target().x());
  EXPECT_EQ(flat(client().observe(batched)), flat(expected_reset));
  client().close(batched);
  client().close(single);
}

TEST_F(BatchResetAfterTest, ResetAfterWithoutExecuteIsRejectedAndChangesNothing) {
  const std::string good = client().create(8);
  const std::string lonely = client().create(9);
  seededReset(client(), good, 3);
  seededReset(client(), lonely, 4);
  client().execute(good, kPose);
  const auto good_before = flat(client().observe(good));
  const auto lonely_before = flat(client().observe(lonely));

  v1::BatchStepRequest req;
  *req.add_items() = stepThenReset(good, 5);
  v1::BatchItem* bad = req.add_items();
  bad->set_session_id(lonely);
  bad->set_reset_after(true);
  v1::BatchStepResponse resp;
  grpc::Status st = client().stub().BatchStep(Client::context().get(), req, &resp);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(st.error_message().find("items[1].reset_after needs execute"), std::string::npos)
      << st.error_message();

  bad->set_execute(true);
  for (double q : kPose) bad->mutable_execute_request()->add_joint_targets(q);
  bad->mutable_reset_after_request()->set_target_mode(v1::TARGET_MODE_EXPLICIT);
  bad->mutable_reset_after_request()->mutable_target()->set_x(5.0);  // off the table
  st = client().stub().BatchStep(Client::context().get(), req, &resp);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(st.error_message().find("items[1].reset_after_request"), std::string::npos)
      << st.error_message();

  EXPECT_EQ(flat(client().observe(good)), good_before);
  EXPECT_EQ(flat(client().observe(lonely)), lonely_before);
  client().close(good);
  client().close(lonely);
}

}  // namespace
}  // namespace reach::testing
