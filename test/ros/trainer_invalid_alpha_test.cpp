// rostest: /trainer/set_alpha refuses NaN, infinite, negative and above-maximum alpha with
// the reason, and nothing changes (reply, parameter server, ~status).
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <rcbc/SetAlpha.h>

#include <cmath>
#include <limits>

#include "set_alpha_requests.h"
#include "trainer_status_recorder.h"

TEST(TrainerInvalidAlpha, RefusedWithTheReasonAndNothingChanges) {
  ros::NodeHandle nh;
  TrainerStatusRecorder recorder(nh);
  ASSERT_TRUE(ros::service::waitForService("/trainer/set_alpha", ros::Duration(30)));
  ASSERT_TRUE(recorder.waitFor([](const auto& s) { return !s.empty(); }, 30));

  ASSERT_NO_FATAL_FAILURE(expectTrainerRefuses({{std::nan(""), "not finite"},
                                                {std::numeric_limits<double>::infinity(), "not finite"},
                                                {-0.1, "outside [0, 1]"},
                                                {1.5, "outside [0, 1]"}},
                                               0.6));
  ASSERT_NO_FATAL_FAILURE(expectStatusesKeep(recorder, 0.6, 60.0, 30));
  // A valid request afterwards still works: the refusals left the service usable.
  rcbc::SetAlpha ok;
  ok.request.alpha = 1.0;
  ASSERT_TRUE(ros::service::call("/trainer/set_alpha", ok));
  EXPECT_TRUE(ok.response.success) << ok.response.message;
  EXPECT_DOUBLE_EQ(ok.response.previous, 0.6);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "trainer_invalid_alpha_test");
  ros::AsyncSpinner spinner(1);
  spinner.start();
  return RUN_ALL_TESTS();
}
