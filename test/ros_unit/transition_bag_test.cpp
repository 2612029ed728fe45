// Transition bags written and read by the real rosbag C++ API (no roscore needed).
#include "rcbc/ros/transition_bag.h"

#include <gtest/gtest.h>
#include <rcbc/Transition.h>
#include <rosbag/bag.h>
#include <std_msgs/String.h>

#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using rcbc::data::DemonstrationDataset;

namespace {
fs::path tempDir() {
  const fs::path dir = fs::temp_directory_path() / ("rcbc_bag_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

DemonstrationDataset sample() {
  DemonstrationDataset d(3, 2);
  for (int i = 0; i < 20; ++i) {
    d.add(Eigen::Vector3d(i, 0.5 * i, -i), Eigen::Vector2d(0.25 * i, -1), i, i == 9 || i == 19);
  }
  return d;
}
}  // namespace

TEST(TransitionBag, RoundTripKeepsEveryPairAndEpisode) {
  const auto path = (tempDir() / "round_trip.bag").string();
  rcbc_ros::writeTransitionBag(path, sample());
  rcbc_ros::BagReadReport report;
  const auto d = rcbc_ros::readTransitionBag(path, rcbc_ros::kDefaultTransitionTopic, &report);
  EXPECT_EQ(report.kept, 20);
  EXPECT_EQ(report.skipped, 0);
  ASSERT_EQ(d.size(), 20);
  EXPECT_EQ(d.observationSize(), 3);
  EXPECT_EQ(d.actionSize(), 2);
  EXPECT_DOUBLE_EQ(d.observations()(1, 7), 3.5);
  EXPECT_DOUBLE_EQ(d.actions()(0, 4), 1.0);
  EXPECT_EQ(d.episodeStarts(), (std::vector<int>{0, 10}));
  EXPECT_FALSE(fs::exists(path + ".tmp"));
}

TEST(TransitionBag, SkipsBadMessagesAndKeepsTheGoodOnes) {
  const auto path = (tempDir() / "mixed.bag").string();
  {
    rosbag::Bag bag(path, rosbag::bagmode::Write);
    rcbc::Transition t;
    t.observation = {1, 2};
    t.action = {0.5};
    bag.write("demonstration", ros::Time(1), t);
    t.observation = {1, 2, 3};  // wrong size
    bag.write("demonstration", ros::Time(2), t);
    t.observation = {std::nanf(""), 2};  // non-finite
    bag.write("demonstration", ros::Time(3), t);
    t.observation = {3, 4};
    bag.write("demonstration", ros::Time(4), t);
  }
  rcbc_ros::BagReadReport report;
  const auto d = rcbc_ros::readTransitionBag(path, "demonstration", &report);
  EXPECT_EQ(report.messages, 4);
  EXPECT_EQ(report.kept, 2);
  EXPECT_EQ(report.skipped, 2);
  EXPECT_NE(report.first_skip_reason.find("sizes"), std::string::npos);
  EXPECT_DOUBLE_EQ(d.observations()(0, 1), 3.0);
}

namespace {
void expectErrorMentions(const std::string& path, const std::string& topic, const std::string& what) {
  try {
    rcbc_ros::readTransitionBag(path, topic);
    FAIL() << "no error for " << path;
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << msg;
  }
}
}  // namespace

TEST(TransitionBag, ClearErrorsForMissingTruncatedWrongTypeAndEmptyTopic) {
  const auto dir = tempDir();
  expectErrorMentions((dir / "missing.bag").string(), "demonstration", "no such file");

  const auto good = (dir / "good.bag").string();
  rcbc_ros::writeTransitionBag(good, sample());
  // A bag cut short (as by a killed recorder) loses its index at the end of the file.
  const auto cut = (dir / "cut.bag").string();
  fs::copy_file(good, cut, fs::copy_options::overwrite_existing);
  fs::resize_file(cut, fs::file_size(good) / 2);
  expectErrorMentions(cut, "demonstration", "rosbag reindex");

  const auto wrong = (dir / "wrong_type.bag").string();
  {
    rosbag::Bag bag(wrong, rosbag::bagmode::Write);
    std_msgs::String s;
    s.data = "not a transition";
    bag.write("demonstration", ros::Time(1), s);
  }
  expectErrorMentions(wrong, "demonstration", "std_msgs/String");
  expectErrorMentions(good, "other_topic", "no messages on topic 'other_topic'");
}

TEST(TransitionBag, ShippedGridWorldDemonstrationEndsAtTheFiftyGoal) {
  const auto d = rcbc_ros::readTransitionBag(RCBC_SOURCE_DIR "/bags/gridworld_demo.bag");
  EXPECT_EQ(d.size(), 19);
  EXPECT_EQ(d.numEpisodes(), 1);
  EXPECT_DOUBLE_EQ(d.rewards().back(), 50.0);
  EXPECT_TRUE(d.dones().back());
}
