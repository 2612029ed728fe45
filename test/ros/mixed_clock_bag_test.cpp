// rostest: a bag of vehicle/state stamped in simulated time (0.02 s per tick from 0) and
// vehicle/command stamped with the wall clock (ros::Time::now() without use_sim_time), as
// `torcs.launch use_sim_time:=false` with a teleop gives, recorded by a real `rosbag record`.
// readVehicleBag refuses it naming the mixed clocks and the fixes; with PairingClock::Receive it
// pairs by the bag's receive time and warns. good/state + good/command in the same bag (the
// commands copy the states' stamps) pair by their stamps with no warning.
#include <gtest/gtest.h>
#include <rcbc/VehicleCommand.h>
#include <rcbc/VehicleState.h>
#include <ros/ros.h>

#include <csignal>
#include <filesystem>

#include "node_process.h"
#include "rcbc/ros/vehicle_demonstrations.h"
#include "rostest_main.h"
#include "vehicle_test_states.h"

namespace fs = std::filesystem;

namespace {

const fs::path kDir = fs::temp_directory_path() / ("rcbc_mixed_clock_bag_" + std::to_string(::getpid()));
constexpr int kTicks = 80;

rcbc::VehicleState state(int k) { return straightDriveState(k, 10.0); }

rcbc::VehicleCommand command(const std_msgs::Header& header) {
  rcbc::VehicleCommand c;
  c.header = header;
  c.steering = 0.1;
  c.throttle = 0.5;
  return c;
}

// Records the bag once for all tests; "" when that worked, else what went wrong. (Not in
// SetUpTestSuite: gtest reports the tests of a suite whose set-up failed as skipped.)
std::string recordBag(const fs::path& bag) {
  fs::create_directories(kDir);
  ros::NodeHandle nh;
  ros::Publisher state_pub = nh.advertise<rcbc::VehicleState>("vehicle/state", 1000);
  ros::Publisher command_pub = nh.advertise<rcbc::VehicleCommand>("vehicle/command", 1000);
  ros::Publisher good_state_pub = nh.advertise<rcbc::VehicleState>("good/state", 1000);
  ros::Publisher good_command_pub = nh.advertise<rcbc::VehicleCommand>("good/command", 1000);
  NodeProcess recorder("rosbag",
                       {"record", "-O", bag.string(), "vehicle/state", "vehicle/command", "good/state",
                        "good/command", "__name:=mixed_clock_recorder"},
                       (kDir / "recorder.log").string());
  const ros::WallTime until = ros::WallTime::now() + ros::WallDuration(60);
  while (ros::WallTime::now() < until &&
         (state_pub.getNumSubscribers() == 0 || command_pub.getNumSubscribers() == 0 ||
          good_state_pub.getNumSubscribers() == 0 || good_command_pub.getNumSubscribers() == 0))
    ros::WallDuration(0.05).sleep();
  if (command_pub.getNumSubscribers() == 0 || good_command_pub.getNumSubscribers() == 0)
    return "rosbag record did not subscribe within 60 s:\n" + recorder.output();
  ros::WallDuration(0.5).sleep();
  for (int k = 0; k < kTicks; ++k) {
    const rcbc::VehicleState s = state(k);
    state_pub.publish(s);
    good_state_pub.publish(s);
    ros::WallDuration(0.004).sleep();  // the driver's answer, a few ms later
    std_msgs::Header wall = s.header;
    wall.stamp = ros::Time::now();  // wall-clock time: this node does not use /clock
    command_pub.publish(command(wall));
    good_command_pub.publish(command(s.header));
    ros::WallDuration(0.046).sleep();
  }
  ros::WallDuration(1.0).sleep();
  recorder.signalGroup(SIGINT);
  if (!recorder.waitExit(30)) return "rosbag record did not stop on SIGINT:\n" + recorder.output();
  // The recorder renames BAG.active to BAG once it has closed it, possibly after its wrapper ended.
  const ros::WallTime closed_by = ros::WallTime::now() + ros::WallDuration(20);
  while (!fs::exists(bag) && ros::WallTime::now() < closed_by) ros::WallDuration(0.05).sleep();
  if (!fs::exists(bag)) return "no " + bag.string() + " after the recorder stopped:\n" + recorder.output();
  return "";
}

class MixedClockBag : public ::testing::Test {
 protected:
  void SetUp() override {
    static const std::string error = recordBag(bag_);
    ASSERT_EQ(error, "");
  }
  static void TearDownTestSuite() { fs::remove_all(kDir); }

  static rcbc_ros::VehiclePairingOptions options(const std::string& prefix, rcbc_ros::PairingClock clock) {
    rcbc_ros::VehiclePairingOptions o;
    o.state_topic = prefix + "/state";
    o.command_topic = prefix + "/command";
    o.clock = clock;
    return o;
  }

  static inline const fs::path bag_ = kDir / "teleop_without_sim_time.bag";
};

TEST_F(MixedClockBag, StampsOnTwoClocksAreNamedWithTheFix) {
  rcbc_ros::VehicleBagReport report;
  try {
    rcbc_ros::readVehicleBag(bag_.string(), options("vehicle", rcbc_ros::PairingClock::Header), &report);
    FAIL() << "a mixed-clock bag was read";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    for (const char* needle : {"mixed clocks", "states on 'vehicle/state' are stamped in simulated time",
                               "commands on 'vehicle/command' in wall-clock time", "use_sim_time:=true",
                               "record_demo.launch", "~pairing_clock receive"}) {
      EXPECT_NE(what.find(needle), std::string::npos) << needle << "\n" << what;
    }
    EXPECT_NE(what.find(bag_.string()), std::string::npos) << what;
  }
}

TEST_F(MixedClockBag, PairingByReceiveTimeIsAnOptionWithAWarning) {
  rcbc_ros::VehicleBagReport report;
  const auto d =
      rcbc_ros::readVehicleBag(bag_.string(), options("vehicle", rcbc_ros::PairingClock::Receive), &report);
  EXPECT_EQ(report.states, kTicks);
  EXPECT_GE(report.kept, kTicks * 9 / 10) << report.summary();
  ASSERT_EQ(report.warnings.size(), 2u);
  EXPECT_NE(report.warnings[0].find("mixed clocks"), std::string::npos) << report.warnings[0];
  EXPECT_NE(report.warnings[1].find("paired by receive time"), std::string::npos) << report.warnings[1];
  EXPECT_EQ(d.size(), report.kept);
}

TEST_F(MixedClockBag, StampsOnOneClockPairByTheirStamps) {
  rcbc_ros::VehicleBagReport report;
  rcbc_ros::readVehicleBag(bag_.string(), options("good", rcbc_ros::PairingClock::Header), &report);
  EXPECT_EQ(report.kept, kTicks) << report.summary();
  EXPECT_TRUE(report.warnings.empty());
}

}  // namespace

int main(int argc, char** argv) { return runRostests(argc, argv, "mixed_clock_bag_test"); }
