// rostest: bad demonstration bags are errors naming the file; the good one is still used.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Log.h>

#include <mutex>
#include <vector>

#include "trainer_status_recorder.h"

TEST(TrainerBadBags, EachBadBagIsNamedAndTheGoodOneIsUsed) {
  ros::NodeHandle nh;
  std::mutex mutex;
  std::vector<std::string> errors, infos;
  const boost::function<void(const rosgraph_msgs::Log::ConstPtr&)> on_log =
      [&](const rosgraph_msgs::Log::ConstPtr& m) {
        if (m->name != "/trainer") return;
        std::lock_guard<std::mutex> lock(mutex);
        (m->level >= rosgraph_msgs::Log::ERROR ? errors : infos).push_back(m->msg);
      };
  ros::Subscriber log = nh.subscribe<rosgraph_msgs::Log>("/rosout", 1000, on_log);
  TrainerStatusRecorder recorder(nh);
  // Training happens: RCBC needs demonstrations, so the good bag was read.
  ASSERT_TRUE(recorder.waitFor([](const auto& s) { return s.size() >= 2; }, 40));
  ros::WallDuration(0.5).sleep();
  std::lock_guard<std::mutex> lock(mutex);
  ASSERT_EQ(errors.size(), 2u);
  EXPECT_NE(errors[0].find("test/ros/trainer_test_params.yaml"), std::string::npos) << errors[0];
  EXPECT_NE(errors[0].find("rosbag reindex"), std::string::npos) << errors[0];
  EXPECT_NE(errors[0].find("continuing with the other bags"), std::string::npos) << errors[0];
  EXPECT_NE(errors[1].find("/nonexistent/demo.bag: no such file"), std::string::npos) << errors[1];
  bool summary = false;
  for (const auto& m : infos)
    summary |= m.find("19 demonstration pairs in 1 episode(s) from 1 of 3 bag(s)") != std::string::npos;
  EXPECT_TRUE(summary);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "trainer_bad_bags_test");
  ros::AsyncSpinner spinner(1);
  spinner.start();
  return RUN_ALL_TESTS();
}
