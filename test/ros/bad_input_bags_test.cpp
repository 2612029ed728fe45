// rostest: demonstration bags that go wrong in the ways real ones do, made here with the real
// tools: a recording whose `rosbag record` was killed with SIGKILL (an unindexed .bag.active),
// the same recording after `rosbag reindex`, a bag cut short, a topic of another type, a bag
// without the topic, a bag whose sizes do not fit the env. readTransitionBag gives each a clear
// error naming the file (and what to do); trainer_node, started on all of them plus the good
// shipped bag, reports each one and trains on the good ones.
#include <gtest/gtest.h>
#include <rcbc/Transition.h>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <std_msgs/String.h>

#include <filesystem>

#include "node_process.h"
#include "rcbc/ros/transition_bag.h"
#include "trainer_status_recorder.h"
#include "wait_until.h"

namespace fs = std::filesystem;

namespace {

const fs::path kDir = fs::temp_directory_path() / ("rcbc_bad_input_bags_" + std::to_string(::getpid()));

std::string errorOf(const std::string& path) {
  try {
    rcbc_ros::readTransitionBag(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

// Records /demonstration with the real `rosbag record` while this test publishes 2-value
// Transitions, then kills the recorder's whole process group with SIGKILL. Returns the
// .bag.active it leaves behind and the number of messages published.
std::string recordAndKill(int* published) {
  const std::string bag = (kDir / "killed.bag").string();
  ros::NodeHandle nh;
  ros::Publisher pub = nh.advertise<rcbc::Transition>("/demonstration", 1000);
  // --chunksize 1 (KB): the recorder writes a chunk every few messages, so the killed file
  // holds complete chunks that `rosbag reindex` can recover.
  NodeProcess recorder("rosbag", {"record", "--chunksize=1", "-O", bag, "/demonstration"},
                       (kDir / "rosbag_record.log").string());
  EXPECT_TRUE(waitUntil([&] { return pub.getNumSubscribers() > 0; }, 30)) << recorder.output();
  rcbc::Transition t;
  int n = 0;
  for (; n < 400; ++n) {
    t.header.stamp = ros::Time::now();
    t.observation = {static_cast<float>(n), 0.5f};
    t.action = {0.25f};
    t.reward = 1.0f;
    t.done = (n % 100) == 99;
    pub.publish(t);
    ros::WallDuration(0.002).sleep();
  }
  const std::string active = bag + ".active";
  // Wait until the recorder has written well past the file header (several chunks).
  EXPECT_TRUE(waitUntil([&] { return fs::exists(active) && fs::file_size(active) > 8000; }, 30))
      << recorder.output();
  ros::WallDuration(0.5).sleep();
  recorder.signalGroup(SIGKILL);
  const auto status = recorder.waitExit(10);
  EXPECT_TRUE(status && WIFSIGNALED(*status) && WTERMSIG(*status) == SIGKILL);
  *published = n;
  return active;
}

}  // namespace

TEST(BadInputBags, EachBadBagIsAClearErrorAndTheTrainerUsesTheGoodOnes) {
  fs::create_directories(kDir);

  // 1. A recorder killed with SIGKILL leaves an unindexed .bag.active.
  int published = 0;
  const std::string active = recordAndKill(&published);
  ASSERT_TRUE(fs::exists(active));
  EXPECT_FALSE(fs::exists(kDir / "killed.bag"));
  const std::string killed_error = errorOf(active);
  EXPECT_NE(killed_error.find(active), std::string::npos) << killed_error;
  EXPECT_NE(killed_error.find("not indexed"), std::string::npos) << killed_error;
  EXPECT_NE(killed_error.find("rosbag reindex " + active), std::string::npos) << killed_error;

  // 2. The hint works: `rosbag reindex` on a copy recovers the recorded messages.
  const std::string reindexed = (kDir / "reindexed.bag").string();
  fs::copy_file(active, reindexed);
  {
    NodeProcess reindex("rosbag", {"reindex", reindexed}, (kDir / "rosbag_reindex.log").string());
    const auto status = reindex.waitExit(60);
    ASSERT_TRUE(status && exitCode(*status) == 0) << reindex.output();
  }
  rcbc_ros::BagReadReport report;
  // The recorded name is "/demonstration"; the trainer's default topic "demonstration" matches it.
  const auto recovered = rcbc_ros::readTransitionBag(reindexed, "demonstration", &report);
  EXPECT_GT(recovered.size(), 0);
  EXPECT_LE(recovered.size(), published);
  EXPECT_EQ(recovered.observationSize(), 2);
  EXPECT_EQ(report.skipped, 0);

  // 3. Cut short (a copy of the shipped demonstration truncated to half).
  const std::string good = RCBC_SOURCE_DIR "/bags/gridworld_demo.bag";
  const std::string cut = (kDir / "cut.bag").string();
  fs::copy_file(good, cut);
  fs::resize_file(cut, fs::file_size(good) / 2);
  const std::string cut_error = errorOf(cut);
  EXPECT_NE(cut_error.find(cut), std::string::npos) << cut_error;
  EXPECT_NE(cut_error.find("rosbag reindex"), std::string::npos) << cut_error;

  // 4. The topic holds another type; 5. the bag has no message on the topic.
  const std::string wrong_type = (kDir / "wrong_type.bag").string();
  const std::string no_topic = (kDir / "no_topic.bag").string();
  {
    rosbag::Bag bag(wrong_type, rosbag::bagmode::Write);
    std_msgs::String s;
    s.data = "up, up, left";
    bag.write("/demonstration", ros::Time(1), s);
  }
  {
    rosbag::Bag bag(no_topic, rosbag::bagmode::Write);
    rcbc::Transition t;
    t.observation = {1, 2};
    t.action = {0};
    bag.write("/other_demonstration", ros::Time(1), t);
  }
  const std::string type_error = errorOf(wrong_type);
  EXPECT_NE(type_error.find(wrong_type), std::string::npos) << type_error;
  EXPECT_NE(type_error.find("holds std_msgs/String, expected rcbc/Transition"), std::string::npos)
      << type_error;
  const std::string topic_error = errorOf(no_topic);
  EXPECT_NE(topic_error.find(no_topic), std::string::npos) << topic_error;
  EXPECT_NE(topic_error.find("no messages on topic 'demonstration'"), std::string::npos) << topic_error;

  // 6. trainer_node (Grid-World, RCBC) on all of them, a missing one, the reindexed recording
  // (readable, but its 2-value observations do not fit Grid-World's one-hot states) and the
  // good shipped bag. Started here, after the bags exist; its parameters come from the .test.
  ros::NodeHandle nh;
  const std::string missing = (kDir / "missing.bag").string();
  nh.setParam("/trainer/demonstrations",
              std::vector<std::string>{active, cut, wrong_type, no_topic, missing, reindexed, good});
  nh.setParam("/trainer/checkpoint_dir", (kDir / "checkpoints").string());
  TrainerStatusRecorder recorder(nh);
  NodeProcess trainer(packageExecutable("trainer_node"), {"__name:=trainer"},
                      (kDir / "trainer.log").string());
  ASSERT_TRUE(recorder.waitFor([](const auto& s) { return s.size() >= 2; }, 60)) << trainer.output();
  std::vector<std::string> errors;
  std::string summary;
  ASSERT_TRUE(nh.getParam("/trainer/demonstration_errors", errors));
  ASSERT_TRUE(nh.getParam("/trainer/demonstration_summary", summary));
  const std::pair<std::string, std::string> expected[] = {
      {active, "rosbag reindex " + active},
      {cut, "rosbag reindex"},
      {wrong_type, "std_msgs/String"},
      {no_topic, "no messages on topic 'demonstration'"},
      {missing, "no such file"},
      {reindexed, "observation/action sizes 2/1 do not match env 'gridworld'"}};
  ASSERT_EQ(errors.size(), std::size(expected)) << summary;
  for (std::size_t i = 0; i < std::size(expected); ++i) {
    EXPECT_NE(errors[i].find(expected[i].first), std::string::npos) << errors[i];
    EXPECT_NE(errors[i].find(expected[i].second), std::string::npos) << errors[i];
    EXPECT_NE(errors[i].find("continuing with the other bags"), std::string::npos) << errors[i];
  }
  EXPECT_EQ(summary, "19 demonstration pairs in 1 episode(s) from 1 of 7 bag(s)");
  // Ctrl-C: the run finishes its iteration, saves and exits 0.
  trainer.signalGroup(SIGINT);
  const auto status = trainer.waitExit(30);
  ASSERT_TRUE(status) << trainer.output();
  EXPECT_EQ(exitCode(*status), 0) << trainer.output();
  fs::remove_all(kDir);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "bad_input_bags_test");
  ros::AsyncSpinner spinner(1);
  spinner.start();
  return RUN_ALL_TESTS();
}
