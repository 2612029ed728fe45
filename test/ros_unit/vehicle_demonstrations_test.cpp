// Vehicle demonstration bags written by the real rosbag C++ API, paired by readVehicleBag.
#include "rcbc/ros/vehicle_demonstrations.h"

#include <gtest/gtest.h>
#include <rcbc/VehicleCommand.h>
#include <rcbc/VehicleState.h>
#include <rosbag/bag.h>
#include <std_msgs/String.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "rcbc/envs/torcs_env.h"
#include "rcbc/ros/vehicle_conversions.h"

namespace fs = std::filesystem;

namespace {

// rcbc/VehicleState as an earlier version of the package might have defined it: the same type
// name, another definition (and md5sum).
constexpr const char* kOldMd5 = "0123456789abcdef0123456789abcdef";
struct OldVehicleState {
  std_msgs::Header header;
  double angle = 0.0;
};

}  // namespace

namespace ros::message_traits {
template <>
struct MD5Sum<OldVehicleState> {
  static const char* value() { return kOldMd5; }
  static const char* value(const OldVehicleState&) { return value(); }
};
template <>
struct DataType<OldVehicleState> {
  static const char* value() { return "rcbc/VehicleState"; }
  static const char* value(const OldVehicleState&) { return value(); }
};
template <>
struct Definition<OldVehicleState> {
  static const char* value() { return "Header header\nfloat64 angle\n"; }
  static const char* value(const OldVehicleState&) { return value(); }
};
template <>
struct HasHeader<OldVehicleState> : TrueType {};
}  // namespace ros::message_traits

namespace ros::serialization {
template <>
struct Serializer<OldVehicleState> {
  template <typename Stream, typename T>
  inline static void allInOne(Stream& stream, T m) {
    stream.next(m.header);
    stream.next(m.angle);
  }
  ROS_DECLARE_ALLINONE_SERIALIZER
};
}  // namespace ros::serialization

namespace {
fs::path tempDir() {
  const fs::path dir = fs::temp_directory_path() / ("rcbc_vehicle_bag_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

// A plausible state at tick k (stamp k x 20 ms + 1 s).
rcbc::VehicleState state(int k, double distance) {
  rcbc::VehicleState s;
  s.header.stamp = ros::Time(1.0 + 0.02 * k);
  s.tick = k;
  s.angle = 0.01 * k;
  s.track_position = -0.1;
  s.speed_x = 10.0 + k;
  s.track_edges.assign(19, 50.0);
  s.wheel_spin.assign(4, 30.0);
  s.rpm = 4000;
  s.gear = 2;
  s.distance_raced = distance;
  return s;
}

rcbc::VehicleCommand answer(const rcbc::VehicleState& s, double steering) {
  rcbc::VehicleCommand c;
  c.header = s.header;  // drivers copy the state's stamp
  c.steering = steering;
  c.throttle = 0.5;
  c.brake = 0.0;
  return c;
}
}  // namespace

TEST(VehicleDemonstrations, PairsAnsweredStatesAndReportsTheRest) {
  const auto path = (tempDir() / "mixed.bag").string();
  {
    rosbag::Bag bag(path, rosbag::bagmode::Write);
    for (int k = 0; k < 10; ++k) {
      const auto s = state(k, 5.0 * k);
      const ros::Time t = s.header.stamp;
      bag.write("/vehicle/state", t, s);
      if (k == 3) continue;  // never answered
      auto c = answer(s, 0.1 * k);
      // Too late: 50 ms after its state it falls in state 7's window, after 7's own answer.
      if (k == 5) c.header.stamp = t + ros::Duration(0.05);
      if (k == 7) c.steering = std::nan("");  // the bridge would reject it
      if (k == 8) c.throttle = 1.5;           // clamped to 1 as the car got it
      bag.write("/vehicle/command", t + ros::Duration(0.001), c);
      if (k == 9)
        bag.write("/vehicle/command", t + ros::Duration(0.002), answer(s, -0.9));  // a second answer
    }
    // Commands before the first state and after the last state's window answer nothing.
    bag.write("/vehicle/command", ros::Time(0.5), answer(state(-25, 0), 0.0));
    bag.write("/vehicle/command", ros::Time(5.0), answer(state(200, 0), 0.0));
  }
  rcbc_ros::VehicleBagReport r;
  const auto d = rcbc_ros::readVehicleBag(path, {}, &r);
  EXPECT_EQ(r.states, 10);
  EXPECT_EQ(r.commands, 12);
  // Kept: 0,1,2,4,6,8,9. Skipped: 3 and 5 (no answer within tolerance), 7 (non-finite answer).
  EXPECT_EQ(r.kept, 7);
  ASSERT_EQ(d.size(), 7);
  EXPECT_EQ(r.skipped(), 3);
  EXPECT_EQ(r.skipped_states["no answering command within 0.02 s"], 2);
  EXPECT_EQ(r.skipped_states["answering command with a non-finite value"], 1);
  EXPECT_EQ(r.clamped, 1);
  EXPECT_EQ(r.extra_answers, 2);      // state 9's second answer, state 5's late one
  EXPECT_EQ(r.unpaired_commands, 2);  // the early and the very late command
  EXPECT_NE(r.summary().find("kept 7 of 10 states"), std::string::npos) << r.summary();

  // Layout: TorcsEnv's own observation function, action = [steering, throttle, brake].
  ASSERT_EQ(d.observationSize(), rcbc::envs::kTorcsObservationSize);
  ASSERT_EQ(d.actionSize(), rcbc::envs::kTorcsActionSize);
  Eigen::VectorXd expected(rcbc::envs::kTorcsObservationSize);
  rcbc::envs::torcsObservation(rcbc_ros::fromMsg(state(4, 20.0)), expected.data());
  EXPECT_TRUE(d.observations().col(3).isApprox(expected));  // 4th kept pair = state 4
  EXPECT_DOUBLE_EQ(d.actions()(0, 3), 0.4);
  EXPECT_DOUBLE_EQ(d.actions()(1, 3), 0.5);
  EXPECT_DOUBLE_EQ(d.actions()(1, 5), 1.0);  // state 8: throttle 1.5 clamped
  EXPECT_DOUBLE_EQ(d.actions()(0, 6), 0.9);  // state 9: the first answer, not the second
  EXPECT_EQ(d.numEpisodes(), 1);
}

TEST(VehicleDemonstrations, RelativeTopicNamesAndRestartsSplitEpisodes) {
  const auto path = (tempDir() / "restart.bag").string();
  {
    rosbag::Bag bag(path, rosbag::bagmode::Write);
    for (int k = 0; k < 6; ++k) {
      const auto s = state(k, k < 3 ? 10.0 * k : 10.0 * (k - 3));  // distance_raced restarts at k = 3
      bag.write("vehicle/state", s.header.stamp, s);
      bag.write("vehicle/command", s.header.stamp, answer(s, 0.0));
    }
  }
  rcbc_ros::VehicleBagReport r;
  rcbc_ros::VehiclePairingOptions o;
  o.state_topic = "/vehicle/state";  // the other form of the recorded name
  const auto d = rcbc_ros::readVehicleBag(path, o, &r);
  EXPECT_EQ(r.kept, 6);
  EXPECT_EQ(d.episodeStarts(), (std::vector<int>{0, 3}));
  EXPECT_EQ(r.episodes, 2);
}

TEST(VehicleDemonstrations, WrongSensorCountIsSkippedWithItsReason) {
  const auto path = (tempDir() / "sensors.bag").string();
  {
    rosbag::Bag bag(path, rosbag::bagmode::Write);
    for (int k = 0; k < 3; ++k) {
      auto s = state(k, k);
      if (k == 1) s.track_edges.resize(5);
      bag.write("/vehicle/state", s.header.stamp, s);
      bag.write("/vehicle/command", s.header.stamp, answer(s, 0.0));
    }
  }
  rcbc_ros::VehicleBagReport r;
  const auto d = rcbc_ros::readVehicleBag(path, {}, &r);
  EXPECT_EQ(d.size(), 2);
  ASSERT_EQ(r.skipped_states.size(), 1u);
  EXPECT_NE(r.skipped_states.begin()->first.find("19"), std::string::npos);
}

TEST(VehicleDemonstrations, WrongTypeOnATopicIsAnErrorNamingTopicAndType) {
  const auto path = (tempDir() / "wrong_type.bag").string();
  {
    rosbag::Bag bag(path, rosbag::bagmode::Write);
    const auto s = state(0, 0);
    bag.write("/vehicle/state", s.header.stamp, s);
    std_msgs::String str;
    str.data = "steer left";
    bag.write("/vehicle/command", s.header.stamp, str);
  }
  try {
    rcbc_ros::readVehicleBag(path);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(path), std::string::npos) << m;
    EXPECT_NE(m.find("/vehicle/command"), std::string::npos) << m;
    EXPECT_NE(m.find("std_msgs/String"), std::string::npos) << m;
  }
}

TEST(VehicleDemonstrations, EmptyTopicsAreErrorsNamingTheTopic) {
  const auto only_states = (tempDir() / "only_states.bag").string();
  {
    rosbag::Bag bag(only_states, rosbag::bagmode::Write);
    const auto s = state(0, 0);
    bag.write("/vehicle/state", s.header.stamp, s);
  }
  try {
    rcbc_ros::readVehicleBag(only_states);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("command topic 'vehicle/command'"), std::string::npos) << e.what();
  }
  const auto other = (tempDir() / "other_topics.bag").string();
  {
    rosbag::Bag bag(other, rosbag::bagmode::Write);
    std_msgs::String str;
    bag.write("/chatter", ros::Time(1), str);
  }
  try {
    rcbc_ros::readVehicleBag(other);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("state topic 'vehicle/state'"), std::string::npos) << e.what();
  }
}

TEST(VehicleDemonstrations, AnotherDefinitionOfTheSameTypeIsToldApart) {
  const auto path = (tempDir() / "old_definition.bag").string();
  {
    rosbag::Bag bag(path, rosbag::bagmode::Write);
    OldVehicleState old;
    old.header.stamp = ros::Time(1.0);
    bag.write("/vehicle/state", ros::Time(1.0), old);
    bag.write("/vehicle/command", ros::Time(1.0), answer(state(0, 0.0), 0.0));
  }
  try {
    rcbc_ros::readVehicleBag(path);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("holds rcbc/VehicleState of another definition (md5sum " + std::string(kOldMd5)),
              std::string::npos)
        << m;
    EXPECT_NE(m.find(ros::message_traits::MD5Sum<rcbc::VehicleState>::value()), std::string::npos) << m;
    EXPECT_NE(m.find("recorded with another version of the message"), std::string::npos) << m;
    EXPECT_EQ(m.find("expected rcbc/VehicleState"), std::string::npos) << m;
  }
}

TEST(VehicleDemonstrations, MissingCorruptAndUnindexedBagsNameTheFile) {
  const auto missing = (tempDir() / "missing.bag").string();
  EXPECT_THROW(
      {
        try {
          rcbc_ros::readVehicleBag(missing);
        } catch (const std::runtime_error& e) {
          EXPECT_NE(std::string(e.what()).find(missing), std::string::npos);
          throw;
        }
      },
      std::runtime_error);
  const auto garbage = (tempDir() / "garbage.bag").string();
  std::ofstream(garbage) << "this is not a bag";
  try {
    rcbc_ros::readVehicleBag(garbage);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(garbage), std::string::npos) << m;
    EXPECT_NE(m.find("is not a rosbag file"), std::string::npos) << m;
    EXPECT_EQ(m.find("reindex"), std::string::npos) << "reindexing cannot make a bag of it: " << m;
  }
  // An empty file and a directory: named as such, without the reindex hint.
  const auto empty = (tempDir() / "empty.bag").string();
  std::ofstream{empty};
  const auto directory = (tempDir() / "a_directory.bag").string();
  fs::create_directories(directory);
  for (const auto& [path, needle] : {std::pair<std::string, std::string>{empty, "is empty (0 bytes)"},
                                     {directory, "is a directory, not a bag file"}}) {
    try {
      rcbc_ros::readVehicleBag(path);
      ADD_FAILURE() << "expected an error for " << path;
    } catch (const std::runtime_error& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find(path + ": " + needle), std::string::npos) << m;
      EXPECT_EQ(m.find("reindex"), std::string::npos) << m;
    }
  }
  // A recording cut short: the index at the end is missing.
  const auto full = (tempDir() / "full.bag").string();
  {
    rosbag::Bag bag(full, rosbag::bagmode::Write);
    for (int k = 0; k < 200; ++k) {
      const auto s = state(k, k);
      bag.write("/vehicle/state", s.header.stamp, s);
      bag.write("/vehicle/command", s.header.stamp, answer(s, 0.0));
    }
  }
  const auto cut = (tempDir() / "cut.bag.active").string();
  fs::copy_file(full, cut, fs::copy_options::overwrite_existing);
  fs::resize_file(cut, fs::file_size(full) / 2);
  try {
    rcbc_ros::readVehicleBag(cut);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(cut), std::string::npos) << m;
    EXPECT_NE(m.find("rosbag reindex"), std::string::npos) << m;
  }
}
