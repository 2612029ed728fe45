// rostest: /trainer/set_alpha refuses NaN, infinite, negative and above-maximum alpha with
// the reason, and nothing changes (reply, parameter server, ~status).
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <rcbc/SetAlpha.h>

#include <cmath>
#include <limits>

#include "trainer_status_recorder.h"

TEST(TrainerInvalidAlpha, RefusedWithTheReasonAndNothingChanges) {
  ros::NodeHandle nh;
  TrainerStatusRecorder recorder(nh);
  ASSERT_TRUE(ros::service::waitForService("/trainer/set_alpha", ros::Duration(30)));
  ASSERT_TRUE(recorder.waitFor([](const auto& s) { return !s.empty(); }, 30));

  struct Case {
    double alpha;
    const char* reason;
  };
  const Case cases[] = {{std::nan(""), "not finite"},
                        {std::numeric_limits<double>::infinity(), "not finite"},
                        {-0.1, "outside [0, 1]"},
                        {1.5, "outside [0, 1]"}};
  for (const auto& c : cases) {
    rcbc::SetAlpha srv;
    srv.request.alpha = c.alpha;
    ASSERT_TRUE(ros::service::call("/trainer/set_alpha", srv));
    EXPECT_FALSE(srv.response.success) << c.alpha;
    EXPECT_DOUBLE_EQ(srv.response.previous, 0.6) << c.alpha;
    EXPECT_NE(srv.response.message.find(c.reason), std::string::npos) << srv.response.message;
    EXPECT_NE(srv.response.message.find("stays 0.6"), std::string::npos) << srv.response.message;
    double param = 0;
    ASSERT_TRUE(ros::param::get("/trainer/alpha", param));
    EXPECT_DOUBLE_EQ(param, 0.6);
  }
  const unsigned after = recorder.lastIteration();
  ASSERT_TRUE(recorder.waitFor([&](const auto& s) { return s.back().iteration >= after + 3; }, 30));
  for (const auto& s : recorder.all()) {
    EXPECT_DOUBLE_EQ(s.alpha, 0.6) << "iteration " << s.iteration;
    EXPECT_DOUBLE_EQ(s.threshold, 60.0) << "iteration " << s.iteration;
  }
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
