// rostest: trainer_node (5 iterations, ~checkpoint_every 2) writes checkpoints at iterations
// 2, 4 and 5 (the end), announces each path on /trainer/checkpoint, and they load.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <std_msgs/String.h>

#include <filesystem>
#include <mutex>
#include <vector>

#include "rcbc/nn/checkpoint.h"

namespace fs = std::filesystem;

namespace {
std::mutex mutex;
std::vector<std::string> announced;
void onCheckpoint(const std_msgs::String::ConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex);
  announced.push_back(msg->data);
}
std::string last() {
  std::lock_guard<std::mutex> lock(mutex);
  return announced.empty() ? "" : announced.back();
}
bool endsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}
}  // namespace

TEST(TrainerCheckpoint, WrittenEveryNIterationsAndAtTheEndAndAnnounced) {
  ros::NodeHandle nh;
  ros::Subscriber sub = nh.subscribe("/trainer/checkpoint", 100, onCheckpoint);
  // trainer_node starts 6 s after this test (see the .test), so every announcement is seen.
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(45);
  while (!endsWith(last(), "ckpt_test_iter000005.ckpt") && ros::WallTime::now() < end)
    ros::WallDuration(0.01).sleep();
  const std::string final_path = last();
  ASSERT_TRUE(endsWith(final_path, "ckpt_test_iter000005.ckpt"))
      << "last announcement: '" << final_path << "'";
  const fs::path dir = fs::path(final_path).parent_path();
  for (int it : {2, 4, 5}) {
    const fs::path p = dir / ("ckpt_test_iter00000" + std::to_string(it) + ".ckpt");
    ASSERT_TRUE(fs::exists(p)) << p;
    const auto cp = rcbc::nn::Checkpoint::load(p.string());
    EXPECT_EQ(cp.meta("iteration"), std::to_string(it));
    EXPECT_EQ(cp.meta("env"), "gridworld");
    EXPECT_EQ(cp.meta("algorithm"), "rcbc");
    EXPECT_EQ(cp.meta("run_name"), "ckpt_test");
  }
  EXPECT_FALSE(fs::exists(dir / "ckpt_test_iter000003.ckpt"));
  EXPECT_TRUE(fs::exists(dir / "ckpt_test.ckpt"));  // the latest under the fixed name
  for (const auto& entry : fs::directory_iterator(dir)) {
    EXPECT_NE(entry.path().extension(), ".tmp") << "left behind: " << entry.path();
  }
  // Each new checkpoint was announced once, in order.
  std::lock_guard<std::mutex> lock(mutex);
  ASSERT_EQ(announced.size(), 3u);
  EXPECT_TRUE(endsWith(announced[0], "ckpt_test_iter000002.ckpt")) << announced[0];
  EXPECT_TRUE(endsWith(announced[1], "ckpt_test_iter000004.ckpt")) << announced[1];
  EXPECT_EQ(announced[2], final_path);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "trainer_checkpoint_test");
  ros::AsyncSpinner spinner(1);
  spinner.start();
  return RUN_ALL_TESTS();
}
