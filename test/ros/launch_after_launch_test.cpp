// rostest: `roslaunch rcbc train.launch` several times on the same roscore, as a user does. Each
// launch must behave as if it were the first: a Grid-World run after a TORCS one does not see the
// TORCS env options, a plain run after a resumed one starts at iteration 1, a plain run after an
// alpha-conditioned one trains one fixed alpha.
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <filesystem>
#include <string>
#include <vector>

#include "node_process.h"
#include "rostest_main.h"

namespace fs = std::filesystem;

namespace {

const fs::path kDir = fs::temp_directory_path() / ("rcbc_launch_after_launch_" + std::to_string(::getpid()));

struct Launch {
  std::string output;
  bool ended = false;
};

// `roslaunch rcbc train.launch ARGS output:=kDir/run_name` on this test's roscore, to its end.
Launch trainLaunch(const std::string& run_name, std::vector<std::string> args, double seconds = 120) {
  args.insert(args.begin(),
              {"rcbc", "train.launch", "output:=" + (kDir / run_name).string(), "run_name:=" + run_name});
  NodeProcess launch("roslaunch", args, (kDir / (run_name + ".log")).string());
  const auto status = launch.waitExit(seconds);
  return {launch.output(), status.has_value()};
}

bool contains(const std::string& text, const std::string& needle) {
  return text.find(needle) != std::string::npos;
}

bool trained(const std::string& run_name) { return fs::exists(kDir / run_name / (run_name + ".ckpt")); }

const std::vector<std::string> kGridWorld = {"config:=gridworld", "checkpoint_every:=0"};

std::vector<std::string> gridWorld(std::vector<std::string> more) {
  more.insert(more.begin(), kGridWorld.begin(), kGridWorld.end());
  return more;
}

// A plain Grid-World launch, one iteration, and what makes it "as if first": it trains from
// scratch (iteration 1 of 1), on the config's one bag, one fixed alpha, with the config's env.
void expectPlainGridWorldAsIfFirst(const std::string& run_name) {
  const Launch plain = trainLaunch(run_name, gridWorld({"iterations:=1"}));
  ASSERT_TRUE(plain.ended) << plain.output;
  EXPECT_TRUE(trained(run_name)) << plain.output;
  EXPECT_TRUE(contains(plain.output, "it 1/1 ")) << plain.output;
  for (const char* leftover : {"unknown option", "resumed from", "correcting the model", "lambda per alpha"})
    EXPECT_FALSE(contains(plain.output, leftover)) << leftover << "\n" << plain.output;
  EXPECT_TRUE(contains(plain.output, "19 demonstration pairs in 1 episode(s) from 1 of 1 bag(s)"))
      << plain.output;
  for (const char* parameter :
       {"/trainer/env_options/max_laps", "/trainer/init_checkpoint", "/trainer/trainer/rcbc/alpha_samples",
        "/trainer/trainer/policy/alpha_conditioned"})
    EXPECT_FALSE(ros::param::has(parameter)) << parameter;
}

class LaunchAfterLaunch : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { fs::create_directories(kDir); }
  static void TearDownTestSuite() { fs::remove_all(kDir); }
};

TEST_F(LaunchAfterLaunch, GridWorldAfterTorcs) {
  // TORCS (its own TORCS on a port no other test uses), one iteration of 2048 steps.
  const Launch torcs =
      trainLaunch("torcs_first", {"iterations:=1", "port:=3931", "checkpoint_every:=0"}, 180);
  ASSERT_TRUE(torcs.ended) << torcs.output;
  ASSERT_TRUE(trained("torcs_first")) << torcs.output;
  ASSERT_TRUE(contains(torcs.output, "on torcs")) << torcs.output;
  ASSERT_TRUE(ros::param::has("/trainer/env_options/max_laps"));  // what the next launch must not see
  expectPlainGridWorldAsIfFirst("grid_after_torcs");
}

TEST_F(LaunchAfterLaunch, PlainAfterResume) {
  const Launch first = trainLaunch("resume_base", gridWorld({"iterations:=2"}));
  ASSERT_TRUE(trained("resume_base")) << first.output;
  const std::string checkpoint = (kDir / "resume_base" / "resume_base.ckpt").string();
  const Launch resumed = trainLaunch(
      "resumed", gridWorld({"iterations:=1", "init_checkpoint:=" + checkpoint, "init_mode:=resume"}));
  ASSERT_TRUE(contains(resumed.output, "resumed from " + checkpoint)) << resumed.output;
  ASSERT_TRUE(contains(resumed.output, "it 3/3 ")) << resumed.output;
  expectPlainGridWorldAsIfFirst("plain_after_resume");
}

TEST_F(LaunchAfterLaunch, PlainAfterAlphaConditioned) {
  const Launch conditioned =
      trainLaunch("conditioned", gridWorld({"iterations:=1", "alpha_samples:=[0.4, 0.8]"}));
  ASSERT_TRUE(trained("conditioned")) << conditioned.output;
  ASSERT_TRUE(contains(conditioned.output, "lambda per alpha 0.4:")) << conditioned.output;
  expectPlainGridWorldAsIfFirst("plain_after_conditioned");
}

TEST_F(LaunchAfterLaunch, DemonstrationsAsAYamlListThenTheConfigsOwn) {
  const Launch listed = trainLaunch(
      "two_bags",
      gridWorld({"iterations:=1", "demonstrations:=[bags/gridworld_demo.bag, bags/gridworld_demo.bag]"}));
  ASSERT_TRUE(trained("two_bags")) << listed.output;
  EXPECT_TRUE(contains(listed.output, "38 demonstration pairs in 2 episode(s) from 2 of 2 bag(s)"))
      << listed.output;
  expectPlainGridWorldAsIfFirst("one_bag");
}

}  // namespace

int main(int argc, char** argv) { return runRostests(argc, argv, "launch_after_launch_test"); }
