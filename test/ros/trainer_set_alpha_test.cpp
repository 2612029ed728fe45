// rostest: /trainer/set_alpha during training changes alpha and the threshold in ~status
// within one iteration, and mirrors alpha to /trainer/alpha.
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <rcbc/SetAlpha.h>

#include "trainer_status_recorder.h"

TEST(TrainerSetAlpha, NewThresholdInStatusWithinOneIteration) {
  ros::NodeHandle nh;
  TrainerStatusRecorder recorder(nh);
  ASSERT_TRUE(ros::service::waitForService("/trainer/set_alpha", ros::Duration(30)));
  // Training is under way: a few iterations with the configured alpha 0.6 (threshold 60).
  ASSERT_TRUE(recorder.waitFor([](const auto& s) { return s.size() >= 3; }, 30));
  for (const auto& s : recorder.all()) {
    EXPECT_DOUBLE_EQ(s.alpha, 0.6);
    EXPECT_DOUBLE_EQ(s.threshold, 60.0);
  }
  double param = 0;
  ASSERT_TRUE(ros::param::get("/trainer/alpha", param));
  EXPECT_DOUBLE_EQ(param, 0.6);

  rcbc::SetAlpha srv;
  srv.request.alpha = 0.35;
  ASSERT_TRUE(ros::service::call("/trainer/set_alpha", srv));
  const unsigned seen = recorder.lastIteration();  // every later status but one must carry 0.35
  EXPECT_TRUE(srv.response.success) << srv.response.message;
  EXPECT_DOUBLE_EQ(srv.response.previous, 0.6);
  EXPECT_NE(srv.response.message.find("0.6 -> 0.35"), std::string::npos) << srv.response.message;
  ASSERT_TRUE(ros::param::get("/trainer/alpha", param));
  EXPECT_DOUBLE_EQ(param, 0.35);

  ASSERT_TRUE(
      recorder.waitFor([&](const auto& s) { return !s.empty() && s.back().iteration >= seen + 3; }, 30));
  bool found_new = false;
  for (const auto& s : recorder.all()) {
    if (s.iteration >= seen + 2) {
      EXPECT_DOUBLE_EQ(s.alpha, 0.35)
          << "iteration " << s.iteration << " (last seen before the call: " << seen << ")";
      EXPECT_DOUBLE_EQ(s.threshold, 35.0) << "iteration " << s.iteration;
      found_new = true;
    }
  }
  EXPECT_TRUE(found_new);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "trainer_set_alpha_test");
  ros::AsyncSpinner spinner(1);
  spinner.start();
  return RUN_ALL_TESTS();
}
