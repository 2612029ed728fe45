// rostest: bad demonstration bags are errors naming the file; the good one is still used.
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <string>
#include <vector>

#include "trainer_status_recorder.h"

TEST(TrainerBadBags, EachBadBagIsNamedAndTheGoodOneIsUsed) {
  ros::NodeHandle nh;
  TrainerStatusRecorder recorder(nh);
  // Training happens: RCBC needs demonstrations, so the good bag was read.
  ASSERT_TRUE(recorder.waitFor([](const auto& s) { return s.size() >= 2; }, 40));
  // The node's report on the parameter server (its /rosout lines say the same, but /rosout
  // is not latched, so a test subscribing late could miss them).
  std::vector<std::string> errors;
  std::string summary;
  ASSERT_TRUE(nh.getParam("/trainer/demonstration_errors", errors));
  ASSERT_TRUE(nh.getParam("/trainer/demonstration_summary", summary));
  ASSERT_EQ(errors.size(), 2u);
  EXPECT_NE(errors[0].find("test/ros/trainer_test_params.yaml"), std::string::npos) << errors[0];
  EXPECT_NE(errors[0].find("is not a rosbag file"), std::string::npos) << errors[0];
  EXPECT_NE(errors[0].find("continuing with the other bags"), std::string::npos) << errors[0];
  EXPECT_NE(errors[1].find("/nonexistent/demo.bag: no such file"), std::string::npos) << errors[1];
  EXPECT_EQ(summary, "19 demonstration pairs in 1 episode(s) from 1 of 3 bag(s)");
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "trainer_bad_bags_test");
  ros::AsyncSpinner spinner(1);
  spinner.start();
  return RUN_ALL_TESTS();
}
