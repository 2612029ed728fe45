// rostest: SIGINT to a training trainer_node -> it saves, announces and exits 0.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <std_msgs/String.h>
#include <sys/wait.h>
#include <unistd.h>

#include <rcbc/TrainingStatus.h>

#include <csignal>
#include <filesystem>
#include <mutex>

#include "rcbc/nn/checkpoint.h"

namespace fs = std::filesystem;

TEST(TrainerSigint, SavesAnnouncesAndExitsZero) {
  ros::NodeHandle nh;
  std::mutex mutex;
  unsigned iteration = 0;
  std::string announced;
  const boost::function<void(const rcbc::TrainingStatus::ConstPtr&)> on_status =
      [&](const rcbc::TrainingStatus::ConstPtr& s) {
        std::lock_guard<std::mutex> lock(mutex);
        iteration = s->iteration;
      };
  const boost::function<void(const std_msgs::String::ConstPtr&)> on_checkpoint =
      [&](const std_msgs::String::ConstPtr& s) {
        std::lock_guard<std::mutex> lock(mutex);
        announced = s->data;
      };
  ros::Subscriber status = nh.subscribe<rcbc::TrainingStatus>("/sigint_trainer/status", 100, on_status);
  ros::Subscriber checkpoint =
      nh.subscribe<std_msgs::String>("/sigint_trainer/checkpoint", 10, on_checkpoint);

  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::execlp("rosrun", "rosrun", "rcbc", "trainer_node", "__name:=sigint_trainer",
             static_cast<char*>(nullptr));
    std::_Exit(127);
  }
  auto seen = [&] {
    std::lock_guard<std::mutex> lock(mutex);
    return iteration;
  };
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(30);
  while (seen() < 3 && ros::WallTime::now() < end) ros::WallDuration(0.01).sleep();
  ASSERT_GE(seen(), 3u) << "trainer_node did not train";
  ASSERT_EQ(::kill(child, SIGINT), 0);
  int wstatus = 0;
  pid_t done = 0;
  const ros::WallTime exit_end = ros::WallTime::now() + ros::WallDuration(20);
  while ((done = ::waitpid(child, &wstatus, WNOHANG)) == 0 && ros::WallTime::now() < exit_end)
    ros::WallDuration(0.01).sleep();
  if (done == 0) {
    ::kill(child, SIGKILL);
    ::waitpid(child, &wstatus, 0);
    FAIL() << "trainer_node did not exit within 20 s of SIGINT";
  }
  ASSERT_TRUE(WIFEXITED(wstatus)) << "killed by signal " << (WIFSIGNALED(wstatus) ? WTERMSIG(wstatus) : 0);
  EXPECT_EQ(WEXITSTATUS(wstatus), 0);

  std::string dir;
  ASSERT_TRUE(ros::param::get("/sigint_trainer/checkpoint_dir", dir));
  const fs::path latest = fs::path(dir) / "sigint.ckpt";
  ASSERT_TRUE(fs::exists(latest)) << latest;
  const auto cp = rcbc::nn::Checkpoint::load(latest.string());
  const unsigned saved = static_cast<unsigned>(std::stoul(cp.meta("iteration")));
  EXPECT_GE(saved, seen());  // the iteration in progress was finished, then saved
  std::lock_guard<std::mutex> lock(mutex);
  EXPECT_EQ(announced, (fs::path(dir) / ("sigint_iter" + std::string(6 - std::to_string(saved).size(), '0') +
                                         std::to_string(saved) + ".ckpt"))
                           .string());
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "trainer_sigint_test");
  ros::AsyncSpinner spinner(1);
  spinner.start();
  return RUN_ALL_TESTS();
}
