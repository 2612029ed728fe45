// rostest: while trainer_node trains RCBC on TORCS, /trainer/set_alpha changes alpha and the
// threshold (alpha x r_max) in ~status within one iteration: the iteration in progress at the
// call may finish with the old value, every later one carries the new value.
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <rcbc/SetAlpha.h>

#include "trainer_status_recorder.h"

TEST(TorcsTrainerSetAlpha, NewThresholdInStatusWithinOneIteration) {
  ros::NodeHandle nh;
  TrainerStatusRecorder recorder(nh);
  // The trainer reads the 18,361-pair demonstration bag and starts TORCS before it serves.
  ASSERT_TRUE(ros::service::waitForService("/trainer/set_alpha", ros::Duration(40)));
  // Training on TORCS is under way with the configured alpha 0.6 (threshold 0.6 x 1000).
  ASSERT_TRUE(recorder.waitFor([](const auto& s) { return s.size() >= 2; }, 40))
      << "fewer than 2 iterations on TORCS";
  for (const auto& s : recorder.all()) {
    EXPECT_DOUBLE_EQ(s.alpha, 0.6);
    EXPECT_DOUBLE_EQ(s.threshold, 600.0);
    EXPECT_GT(s.env_steps, 0u);
  }

  rcbc::SetAlpha srv;
  srv.request.alpha = 0.35;
  const unsigned before = recorder.lastIteration();
  ASSERT_TRUE(ros::service::call("/trainer/set_alpha", srv));
  // Published after the call returned: at most the iteration in progress (before + 1, or one
  // that finished while the reply travelled) can still carry the old value.
  const unsigned seen = recorder.lastIteration();
  EXPECT_TRUE(srv.response.success) << srv.response.message;
  EXPECT_DOUBLE_EQ(srv.response.previous, 0.6);
  EXPECT_NE(srv.response.message.find("0.6 -> 0.35"), std::string::npos) << srv.response.message;
  double param = 0;
  ASSERT_TRUE(ros::param::get("/trainer/alpha", param));
  EXPECT_DOUBLE_EQ(param, 0.35);

  ASSERT_TRUE(
      recorder.waitFor([&](const auto& s) { return !s.empty() && s.back().iteration >= seen + 3; }, 40))
      << "training stopped after iteration " << recorder.lastIteration();
  unsigned first_new = 0;
  for (const auto& s : recorder.all()) {
    if (s.iteration <= before) {
      EXPECT_DOUBLE_EQ(s.alpha, 0.6) << "iteration " << s.iteration << " ended before the call";
    }
    if (s.alpha == 0.35 && first_new == 0) first_new = s.iteration;
    if (s.iteration >= seen + 2) {
      EXPECT_DOUBLE_EQ(s.alpha, 0.35)
          << "iteration " << s.iteration << " (last seen after the call: " << seen << ")";
      EXPECT_DOUBLE_EQ(s.threshold, 350.0) << "iteration " << s.iteration;
    }
  }
  std::printf(
      "set_alpha 0.35 with iteration %u done (%u after the reply); first status with 0.35: iteration %u\n",
      before, seen, first_new);
  ASSERT_GT(first_new, 0u) << "no status carried the new alpha";
  EXPECT_LE(first_new, seen + 2) << "the new threshold took more than one iteration";
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "torcs_trainer_set_alpha_test");
  ros::AsyncSpinner spinner(1);
  spinner.start();
  return RUN_ALL_TESTS();
}
