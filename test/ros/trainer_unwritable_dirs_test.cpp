// rostest: trainer_node's checkpoint and log directories are checked at start (a probe file is
// created and removed): one it cannot write to stops it with exit status 1, the parameter, the
// directory and the system's reason, before any training. A checkpoint write that fails later
// (its .tmp path is taken by a directory) is reported on /rosout and ~status; training goes on
// and the next checkpoint is written.
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "node_process.h"
#include "rostest_main.h"
#include "trainer_status_recorder.h"

namespace fs = std::filesystem;

namespace {

const fs::path kDir = fs::temp_directory_path() / ("rcbc_unwritable_dirs_" + std::to_string(::getpid()));

// The trainer parameters the .test loaded into /trainer_base, copied to /<name> with `changes`.
void trainerParams(const std::string& name, const std::map<std::string, XmlRpc::XmlRpcValue>& changes) {
  XmlRpc::XmlRpcValue base;
  ASSERT_TRUE(ros::param::get("/trainer_base", base));
  ros::param::del("/" + name);
  ros::param::set("/" + name, base);
  ros::param::set("/" + name + "/checkpoint_dir", (kDir / name).string());
  for (const auto& [key, value] : changes) ros::param::set("/" + name + "/" + key, value);
}

XmlRpc::XmlRpcValue str(const fs::path& p) { return XmlRpc::XmlRpcValue(p.string()); }

using Outcome = ProcessOutcome;

Outcome runTrainer(const std::string& name, double seconds = 60) {
  return runToEnd(packageExecutable("trainer_node"), {"__name:=" + name}, (kDir / (name + ".log")).string(),
                  seconds);
}

bool contains(const std::string& text, const std::string& needle) {
  return text.find(needle) != std::string::npos;
}

// A directory even root cannot create files in: the immutable attribute (ext4, as /tmp here).
// Empty when the file system does not support it.
fs::path immutableDirectory(const std::string& name) {
  const fs::path dir = kDir / name;
  fs::create_directories(dir);
  if (std::system(("chattr +i '" + dir.string() + "' 2>/dev/null").c_str()) != 0) return {};
  return dir;
}

void releaseImmutable(const fs::path& dir) {
  if (!dir.empty()) (void)std::system(("chattr -i '" + dir.string() + "' 2>/dev/null").c_str());
}

void expectRefusedBeforeTraining(const Outcome& o, const std::string& parameter, const fs::path& dir,
                                 const std::string& reason) {
  EXPECT_EQ(o.code, 1) << o.output;
  EXPECT_TRUE(contains(o.output, "FATAL")) << o.output;
  EXPECT_TRUE(contains(o.output, "parameter /" + parameter + " = '" + dir.string() + "'")) << o.output;
  EXPECT_TRUE(contains(o.output, reason)) << o.output;
  EXPECT_TRUE(contains(o.output, "nothing was trained")) << o.output;
  EXPECT_FALSE(contains(o.output, "trainer: it 1")) << o.output;
  EXPECT_FALSE(contains(o.output, "demonstration pairs")) << "the bags were read before the check:\n"
                                                          << o.output;
}

class TrainerUnwritableDirs : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { fs::create_directories(kDir); }
  static void TearDownTestSuite() { fs::remove_all(kDir); }
};

TEST_F(TrainerUnwritableDirs, ImmutableCheckpointDirIsRefusedAtStartWithTheReason) {
  const fs::path dir = immutableDirectory("immutable_checkpoints");
  if (dir.empty()) GTEST_SKIP() << "chattr +i is not supported under " << kDir;
  trainerParams("t_immutable", {{"checkpoint_dir", str(dir)}, {"iterations", XmlRpc::XmlRpcValue(2)}});
  const Outcome o = runTrainer("t_immutable");
  releaseImmutable(dir);
  expectRefusedBeforeTraining(o, "t_immutable/checkpoint_dir", dir, "Operation not permitted");
  EXPECT_TRUE(fs::is_empty(dir)) << "the probe file was left behind";
}

TEST_F(TrainerUnwritableDirs, CheckpointDirUnderARegularFileIsRefusedAtStart) {
  const fs::path file = kDir / "a_file";
  std::ofstream(file) << "not a directory\n";
  const fs::path dir = file / "checkpoints";
  trainerParams("t_under_file", {{"checkpoint_dir", str(dir)}, {"iterations", XmlRpc::XmlRpcValue(2)}});
  expectRefusedBeforeTraining(runTrainer("t_under_file"), "t_under_file/checkpoint_dir", dir,
                              "Not a directory");
}

TEST_F(TrainerUnwritableDirs, UnwritableLogDirIsRefusedAtStartWithTheReason) {
  const fs::path file = kDir / "another_file";
  std::ofstream(file) << "not a directory\n";
  const fs::path dir = file / "logs";
  trainerParams("t_log", {{"log_dir", str(dir)}, {"iterations", XmlRpc::XmlRpcValue(2)}});
  expectRefusedBeforeTraining(runTrainer("t_log"), "t_log/log_dir", dir, "Not a directory");
}

TEST_F(TrainerUnwritableDirs, FailedCheckpointWriteKeepsTrainingAndIsRetriedAtTheNext) {
  ros::NodeHandle nh;
  TrainerStatusRecorder statuses(nh);
  trainerParams("trainer", {{"iterations", XmlRpc::XmlRpcValue(6)},
                            {"checkpoint_every", XmlRpc::XmlRpcValue(2)},
                            {"run_name", XmlRpc::XmlRpcValue("mid")},
                            // About a second per iteration, so the statuses reach this subscriber.
                            {"trainer/ppo/steps_per_iteration", XmlRpc::XmlRpcValue(32768)}});
  // The save at iteration 4 writes mid_iter000004.ckpt.tmp first: a directory of that name
  // makes the open fail (EISDIR) as a full or read-only disk would.
  const fs::path checkpoints = kDir / "trainer";
  const fs::path blocked = checkpoints / "mid_iter000004.ckpt.tmp";
  fs::create_directories(blocked / "keep");
  const Outcome o = runTrainer("trainer", 150);
  ASSERT_EQ(o.code, 0) << o.output;
  EXPECT_TRUE(contains(o.output, "checkpoint at iteration 4 not saved")) << o.output;
  EXPECT_TRUE(contains(o.output, "Is a directory")) << o.output;
  EXPECT_TRUE(contains(
      o.output, "training goes on, the last good one is " + (checkpoints / "mid_iter000002.ckpt").string()))
      << o.output;
  EXPECT_TRUE(contains(o.output, "trainer: it 5/6")) << o.output;
  EXPECT_TRUE(fs::exists(checkpoints / "mid_iter000002.ckpt"));
  EXPECT_FALSE(fs::exists(checkpoints / "mid_iter000004.ckpt"));
  EXPECT_TRUE(fs::exists(checkpoints / "mid_iter000006.ckpt")) << o.output;
  EXPECT_TRUE(fs::exists(checkpoints / "mid.ckpt"));

  ASSERT_TRUE(
      statuses.waitFor([](const auto& all) { return !all.empty() && all.back().iteration == 6; }, 10));
  const auto all = statuses.all();
  bool saw_failure = false;
  for (const auto& s : all) {
    SCOPED_TRACE("iteration " + std::to_string(s.iteration));
    if (s.iteration == 4 || s.iteration == 5) {
      EXPECT_TRUE(contains(s.checkpoint_error, "checkpoint at iteration 4 not saved")) << s.checkpoint_error;
      saw_failure = true;
    } else {
      EXPECT_EQ(s.checkpoint_error, "");
    }
  }
  EXPECT_TRUE(saw_failure) << "no ~status of iteration 4 or 5 was received (" << all.size() << " in all)";
}

}  // namespace

int main(int argc, char** argv) { return runRostests(argc, argv, "trainer_unwritable_dirs_test"); }
