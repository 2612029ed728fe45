// record_demo.launch writes a bag with both topics; read back with the rosbag C++ API.
#include <sys/stat.h>

#include <cstdio>
#include <string>

#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <rcbc/VehicleCommand.h>
#include <rcbc/VehicleState.h>

namespace {

bool exists(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0;
}

TEST(RecordDemo, BagHoldsStateAndCommand) {
  ros::NodeHandle private_nh("~");  // keeps the node up (ros::ok()) for the whole test
  std::string path;
  ASSERT_TRUE(private_nh.getParam("bag", path)) << "~bag (the bag path) is not set";
  // rosbag record writes <path>.active and renames it to <path> once the bag is closed.
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(50.0);
  while (!exists(path) && ros::ok() && ros::WallTime::now() < give_up) ros::WallDuration(0.1).sleep();
  ASSERT_TRUE(exists(path)) << path << " was not written within 50 s";

  rosbag::Bag bag(path, rosbag::bagmode::Read);
  std::size_t states = 0, commands = 0, gaps = 0;
  std::uint64_t previous_tick = 0;
  for (const rosbag::MessageInstance& mi : rosbag::View(bag, rosbag::TopicQuery("vehicle/state"))) {
    auto s = mi.instantiate<rcbc::VehicleState>();
    ASSERT_NE(s, nullptr) << "vehicle/state is not rcbc/VehicleState";
    if (states > 0 && s->tick != previous_tick + 1) ++gaps;
    previous_tick = s->tick;
    ++states;
  }
  double max_throttle = 0.0;
  for (const rosbag::MessageInstance& mi : rosbag::View(bag, rosbag::TopicQuery("vehicle/command"))) {
    auto c = mi.instantiate<rcbc::VehicleCommand>();
    ASSERT_NE(c, nullptr) << "vehicle/command is not rcbc/VehicleCommand";
    max_throttle = std::max(max_throttle, c->throttle);
    ++commands;
  }
  bag.close();
  std::printf("%s: %zu states, %zu commands, %zu tick gaps\n", path.c_str(), states, commands, gaps);
  // 10 s of simulated time at 50 Hz, recorded from the race start.
  EXPECT_GE(states, 450u);
  EXPECT_GE(commands, 450u);
  EXPECT_EQ(gaps, 0u) << "the recording skipped states";
  EXPECT_GT(max_throttle, 0.1) << "the expert never drove";
  std::remove(path.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "record_demo_test");
  return RUN_ALL_TESTS();
}
