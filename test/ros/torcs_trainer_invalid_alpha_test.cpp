// rostest: while trainer_node trains RCBC on TORCS, /trainer/set_alpha refuses a NaN alpha and
// alphas outside [~alpha_min, ~alpha_max] = [0.2, 0.9] with the reason, and nothing changes:
// the reply's previous value, /trainer/alpha and the alpha and threshold of every later ~status.
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <cmath>

#include "set_alpha_requests.h"
#include "trainer_status_recorder.h"

TEST(TorcsTrainerInvalidAlpha, RefusedAndNothingChanges) {
  ros::NodeHandle nh;
  TrainerStatusRecorder recorder(nh);
  ASSERT_TRUE(ros::service::waitForService("/trainer/set_alpha", ros::Duration(40)));
  ASSERT_TRUE(recorder.waitFor([](const auto& s) { return !s.empty(); }, 40)) << "no iteration on TORCS";

  // 0.1 and 0.95 are valid for Trainer::setAlpha but outside this node's configured range.
  ASSERT_NO_FATAL_FAILURE(expectTrainerRefuses({{std::nan(""), "not finite"},
                                                {0.1, "outside [0.2, 0.9]"},
                                                {0.95, "outside [0.2, 0.9]"},
                                                {-1.0, "outside [0.2, 0.9]"}},
                                               0.6));
  ASSERT_NO_FATAL_FAILURE(expectStatusesKeep(recorder, 0.6, 600.0, 40));
  const auto all = recorder.all();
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
