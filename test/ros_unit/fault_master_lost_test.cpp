// roscore goes away (kill -9 of rosmaster) while the expert drives TORCS through the bridge
// and a trainer trains (Grid-World): every node notices within about a second, the bridge
// brakes the car to a standstill, the trainer saves a checkpoint, and each node exits with
// MasterWatch::kExitCode and a message naming the lost master, so that roslaunch `respawn`
// can restart it. The test starts its own rosmaster on a free port (a
// rostest cannot: killing its master would end the test harness too).
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <ros/ros.h>

#include <rcbc/TrainingStatus.h>
#include <rcbc/VehicleCommand.h>
#include <rcbc/VehicleState.h>

#include "../ros/policy_test_checkpoints.h"
#include "rcbc/common/loopback_port.h"
#include "rcbc/ros/master_watch.h"

namespace fs = std::filesystem;

namespace {

// The built node: next to this test binary, else under a sourced workspace ($CMAKE_PREFIX_PATH).
std::string findProgram(const std::string& name) {
  std::vector<fs::path> dirs{fs::read_symlink("/proc/self/exe").parent_path()};
  if (const char* p = std::getenv("CMAKE_PREFIX_PATH")) {
    std::stringstream ss(p);
    std::string d;
    while (std::getline(ss, d, ':'))
      if (!d.empty()) dirs.push_back(fs::path(d) / "lib" / "rcbc");
  }
  for (const auto& d : dirs)
    if (::access((d / name).c_str(), X_OK) == 0) return (d / name).string();
  return "";
}

// A child process with stdout and stderr in `log`.
struct Child {
  pid_t pid = -1;
  std::string name, log;
  int status = 0;
  bool exited = false;
  ros::WallTime exit_time;

  void start(const std::vector<std::string>& argv, const std::string& log_path) {
    log = log_path;
    pid = ::fork();
    if (pid == 0) {
      const int fd = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      std::vector<char*> args;
      for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
      args.push_back(nullptr);
      ::execv(args[0], args.data());
      std::perror("execv");
      ::_exit(127);
    }
  }
  bool poll() {
    if (!exited && pid > 0 && ::waitpid(pid, &status, WNOHANG) == pid) {
      exited = true;
      exit_time = ros::WallTime::now();
    }
    return exited;
  }
  void stop() {
    if (pid > 0 && !poll()) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
    }
  }
  int exitCode() const { return exited && WIFEXITED(status) ? WEXITSTATUS(status) : -1; }
  std::string output() const {
    std::ifstream in(log);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
};

TEST(FaultMasterLost, NodesExitNonZeroAndTheBridgeBrakes) {
  const std::string bridge_exe = findProgram("torcs_bridge_node"),
                    expert_exe = findProgram("expert_driver_node"), policy_exe = findProgram("policy_node"),
                    trainer_exe = findProgram("trainer_node");
  ASSERT_FALSE(bridge_exe.empty() || expert_exe.empty() || policy_exe.empty() || trainer_exe.empty())
      << "torcs_bridge_node, expert_driver_node or policy_node not found next to the test or in "
         "$CMAKE_PREFIX_PATH/lib/rcbc (build the workspace and source devel/setup.bash)";
  const int port = rcbc::freeLoopbackPort(SOCK_STREAM);
  ASSERT_GT(port, 0);
  const std::string uri = "http://127.0.0.1:" + std::to_string(port);
  const fs::path dir = fs::temp_directory_path() / ("rcbc_fault_master_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  ::setenv("ROS_MASTER_URI", uri.c_str(), 1);
  ::setenv("ROS_LOG_DIR", dir.c_str(), 1);
  ::setenv("ROS_HOSTNAME", "127.0.0.1", 1);

  Child master, bridge, expert, policy, trainer;
  master.start({"/usr/bin/python3", "/usr/bin/rosmaster", "--core", "-p", std::to_string(port)},
               (dir / "master.log").string());
  int argc = 1;
  char name[] = "fault_master_lost_test";
  char* argv[] = {name, nullptr};
  ros::init(argc, argv, "fault_master_lost_test", ros::init_options::NoSigintHandler);
  const ros::WallTime up_by = ros::WallTime::now() + ros::WallDuration(20.0);
  while (!ros::master::check() && ros::WallTime::now() < up_by) ros::WallDuration(0.1).sleep();
  ASSERT_TRUE(ros::master::check()) << "rosmaster did not come up at " << uri << ": " << master.output();

  ros::param::set("/use_sim_time", false);
  ros::param::set("/torcs_bridge/port", 0);
  ros::param::set("/torcs_bridge/laps", 20);
  ros::param::set("/torcs_bridge/wait_for_subscribers", 3);  // the test, the expert, the policy
  const std::string checkpoint = writeTorcsPolicy("master_lost.ckpt", 0.8, false, 5);
  ros::param::set("/policy/policy", checkpoint);
  ros::param::set("/policy/command_topic", "policy/unused_command");  // the expert drives
  ros::param::set("/policy/checkpoint_topic", "");
  ros::param::set("/trainer/env", "gridworld");
  ros::param::set("/trainer/iterations", 0);  // until stopped
  ros::param::set("/trainer/checkpoint_every", 0);
  ros::param::set("/trainer/checkpoint_dir", (dir / "checkpoints").string());
  fs::create_directories(dir / "checkpoints");

  std::mutex m;
  double max_speed = 0.0, last_speed = -1.0;
  int torcs_pid = -1;
  ros::WallTime kill_time;
  struct Applied {
    ros::WallTime received;
    rcbc::VehicleCommand c;
  };
  std::vector<Applied> applied;
  ros::NodeHandle nh;
  auto state_sub =
      nh.subscribe<rcbc::VehicleState>("vehicle/state", 1000, [&](const rcbc::VehicleState::ConstPtr& s) {
        std::lock_guard<std::mutex> lock(m);
        max_speed = std::max(max_speed, s->speed_x);
        last_speed = s->speed_x;
      });
  auto applied_sub = nh.subscribe<rcbc::VehicleCommand>("vehicle/applied_command", 100000,
                                                        [&](const rcbc::VehicleCommand::ConstPtr& c) {
                                                          std::lock_guard<std::mutex> lock(m);
                                                          if (!kill_time.isZero())
                                                            applied.push_back({ros::WallTime::now(), *c});
                                                        });
  auto diag_sub = nh.subscribe<diagnostic_msgs::DiagnosticArray>(
      "/diagnostics", 100, [&](const diagnostic_msgs::DiagnosticArray::ConstPtr& a) {
        for (const auto& st : a->status)
          for (const auto& kv : st.values)
            if (kv.key == "TORCS pid") {
              std::lock_guard<std::mutex> lock(m);
              torcs_pid = std::atoi(kv.value.c_str());
            }
      });
  std::uint32_t trainer_iterations = 0;
  auto status_sub =
      nh.subscribe<rcbc::TrainingStatus>("/trainer/status", 10, [&](const rcbc::TrainingStatus::ConstPtr& s) {
        std::lock_guard<std::mutex> lock(m);
        trainer_iterations = s->iteration;
      });
  ros::AsyncSpinner spinner(2);
  spinner.start();

  bridge.start({bridge_exe, "__name:=torcs_bridge"}, (dir / "bridge.log").string());
  expert.start({expert_exe, "__name:=expert_driver"}, (dir / "expert.log").string());
  policy.start({policy_exe, "__name:=policy"}, (dir / "policy.log").string());
  trainer.start({trainer_exe, "__name:=trainer"}, (dir / "trainer.log").string());
  auto cleanup = [&] {
    for (Child* c : {&bridge, &expert, &policy, &trainer, &master}) c->stop();
  };

  // Drive up to speed.
  const ros::WallTime drive_by = ros::WallTime::now() + ros::WallDuration(60.0);
  auto fast = [&] {
    std::lock_guard<std::mutex> lock(m);
    return max_speed > 12.0 && torcs_pid > 0 && trainer_iterations >= 3;
  };
  while (!fast() && ros::WallTime::now() < drive_by && !bridge.poll()) ros::WallDuration(0.05).sleep();
  if (!fast()) {
    cleanup();
    FAIL() << "the car never reached 12 m/s (max " << max_speed << ") or the trainer did not train\nbridge:\n"
           << bridge.output() << "\nexpert:\n"
           << expert.output() << "\ntrainer:\n"
           << trainer.output();
  }

  // roscore goes away.
  {
    std::lock_guard<std::mutex> lock(m);
    kill_time = ros::WallTime::now();
  }
  ASSERT_EQ(::kill(master.pid, SIGKILL), 0);
  ::waitpid(master.pid, &master.status, 0);
  master.exited = true;

  const ros::WallTime exit_by = ros::WallTime::now() + ros::WallDuration(20.0);
  while (!(bridge.poll() & expert.poll() & policy.poll() & trainer.poll()) && ros::WallTime::now() < exit_by)
    ros::WallDuration(0.01).sleep();
  cleanup();
  spinner.stop();

  const std::string lost = "roscore at " + uri + " is gone";
  for (Child* c : {&bridge, &expert, &policy, &trainer}) {
    const std::string out = c->output();
    EXPECT_TRUE(c->exited) << c->log << " did not exit within 20 s of the master's death:\n" << out;
    EXPECT_EQ(c->exitCode(), rcbc_ros::MasterWatch::kExitCode) << c->log << ":\n" << out;
    EXPECT_NE(out.find(lost), std::string::npos) << c->log << " does not say '" << lost << "':\n" << out;
    if (c->exited)
      std::printf("%s exited %.2f s after the master's death (status %d)\n", c->log.c_str(),
                  (c->exit_time - kill_time).toSec(), c->exitCode());
  }
  // Nodes that only spin notice within about a second (checks every 0.25 s, 2 failures).
  EXPECT_LT((expert.exit_time - kill_time).toSec(), 2.0);
  EXPECT_LT((policy.exit_time - kill_time).toSec(), 2.0);
  EXPECT_LT((trainer.exit_time - kill_time).toSec(), 3.0);
  // The trainer saved its work on the way out (it is not respawned: a new run resumes from it).
  EXPECT_TRUE(fs::exists(dir / "checkpoints" / "ppo_gridworld.ckpt")) << trainer.output();
  const std::string bridge_out = bridge.output();
  EXPECT_NE(bridge_out.find("braked from"), std::string::npos) << bridge_out;

  // The car: braked (full brake, no throttle, wheel centred) from the moment the bridge knew,
  // and at a standstill when the bridge exited.
  std::lock_guard<std::mutex> lock(m);
  ASSERT_FALSE(applied.empty()) << "no applied command after the master's death";
  // The tail of the stream (the bridge braking to a standstill before it exits): the safe action.
  int braked = 0;
  for (auto it = applied.rbegin();
       it != applied.rend() && it->c.brake == 1.0 && it->c.throttle == 0.0 && it->c.steering == 0.0; ++it)
    ++braked;
  EXPECT_GE(braked, 10) << "the last actions before the bridge exited were not all the safe action";
  EXPECT_LT(last_speed, 0.5) << "the car was not stopped when the bridge exited";
  std::printf("car: %.1f m/s before, %.2f m/s at the bridge's exit; the last %d actions braked\n", max_speed,
              last_speed, braked);
  // The bridge took its TORCS with it.
  ASSERT_GT(torcs_pid, 0);
  EXPECT_NE(::kill(torcs_pid, 0), 0) << "torcs-bin (pid " << torcs_pid << ") outlived the bridge";
  std::error_code ec;
  fs::remove_all(policyTestDir(), ec);
  if (!::testing::Test::HasFailure()) fs::remove_all(dir, ec);  // else the nodes' logs stay for a look
}

}  // namespace
