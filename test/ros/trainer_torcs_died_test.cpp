// rostest: kill -9 of the torcs-bin that trainer_node's TORCS env started, during training. The
// env relaunches TORCS and the training completes; the trainer reports the death on /rosout
// (an ERROR line with the iteration), where a user watching the node sees it.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Log.h>

#include <csignal>
#include <filesystem>
#include <mutex>
#include <string>
#include <vector>

#include "../bench/proc_scan.h"
#include "node_process.h"
#include "rostest_main.h"
#include "trainer_status_recorder.h"

namespace fs = std::filesystem;

TEST(TrainerTorcsDied, DeathIsReportedOnRosoutAndTrainingGoesOn) {
  ros::NodeHandle nh;
  TrainerStatusRecorder statuses(nh);
  std::mutex m;
  std::vector<std::string> errors;  // the trainer's ERROR lines on /rosout
  auto rosout = nh.subscribe<rosgraph_msgs::Log>("/rosout", 1000, [&](const rosgraph_msgs::Log::ConstPtr& l) {
    std::lock_guard<std::mutex> lock(m);
    if (l->name == "/trainer" && l->level == rosgraph_msgs::Log::ERROR) errors.push_back(l->msg);
  });
  const fs::path log =
      fs::temp_directory_path() / ("rcbc_trainer_torcs_died_" + std::to_string(::getpid()) + ".log");
  NodeProcess trainer(packageExecutable("trainer_node"), {"__name:=trainer"}, log.string());

  // After the first iteration, kill the TORCS it trains on.
  ASSERT_TRUE(statuses.waitFor([](const auto& s) { return !s.empty(); }, 90)) << trainer.output();
  const std::vector<int> torcs = childrenNamed("torcs-bin", trainer.pid());
  ASSERT_EQ(torcs.size(), 1u) << "torcs-bin children of the trainer";
  ASSERT_EQ(::kill(torcs[0], SIGKILL), 0);

  const auto status = trainer.waitExit(120);
  ASSERT_TRUE(status.has_value()) << trainer.output();
  EXPECT_EQ(exitCode(*status), 0) << trainer.output();
  EXPECT_TRUE(statuses.waitFor([](const auto& s) { return !s.empty() && s.back().iteration == 6; }, 5));
  const std::string output = trainer.output();
  EXPECT_NE(output.find("TORCS died 1 time(s) during iteration"), std::string::npos) << output;
  EXPECT_NE(output.find("the env relaunched it and training goes on"), std::string::npos) << output;
  ros::WallDuration(1.0).sleep();  // /rosout may run behind the node's own output
  std::lock_guard<std::mutex> lock(m);
  bool on_rosout = false;
  for (const auto& e : errors) on_rosout = on_rosout || e.find("TORCS died 1 time(s)") != std::string::npos;
  EXPECT_TRUE(on_rosout) << errors.size() << " ERROR line(s) of /trainer on /rosout";
  fs::remove(log);
}

int main(int argc, char** argv) { return runRostests(argc, argv, "trainer_torcs_died_test"); }
