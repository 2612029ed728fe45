// rostest: while trainer_node trains RCBC on TORCS, /trainer/set_alpha refuses a NaN alpha and
// alphas outside [~alpha_min, ~alpha_max] = [0.2, 0.9] with the reason, and nothing changes:
// the reply's previous value, /trainer/alpha and the alpha and threshold of every later ~status.
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <rcbc/SetAlpha.h>

#include <cmath>

#include "trainer_status_recorder.h"

TEST(TorcsTrainerInvalidAlpha, RefusedAndNothingChanges) {
  ros::NodeHandle nh;
  TrainerStatusRecorder recorder(nh);
  ASSERT_TRUE(ros::service::waitForService("/trainer/set_alpha", ros::Duration(40)));
  ASSERT_TRUE(recorder.waitFor([](const auto& s) { return !s.empty(); }, 40)) << "no iteration on TORCS";

  struct Case {
    double alpha;
    const char* reason;
  };
  // 0.1 and 0.95 are valid for Trainer::setAlpha but outside this node's configured range.
  const Case cases[] = {{std::nan(""), "not finite"},
                        {0.1, "outside [0.2, 0.9]"},
                        {0.95, "outside [0.2, 0.9]"},
                        {-1.0, "outside [0.2, 0.9]"}};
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
  ASSERT_TRUE(recorder.waitFor([&](const auto& s) { return s.back().iteration >= after + 3; }, 40))
      << "training stopped after iteration " << recorder.lastIteration();
  const auto all = recorder.all();
  for (const auto& s : all) {
    EXPECT_DOUBLE_EQ(s.alpha, 0.6) << "iteration " << s.iteration;
    EXPECT_DOUBLE_EQ(s.threshold, 600.0) << "iteration " << s.iteration;
  }
  std::printf("4 invalid alphas refused; iterations %u..%u all at alpha 0.6, threshold 600\n",
              all.front().iteration, all.back().iteration);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "torcs_trainer_invalid_alpha_test");
  ros::AsyncSpinner spinner(1);
  spinner.start();
  return RUN_ALL_TESTS();
}
