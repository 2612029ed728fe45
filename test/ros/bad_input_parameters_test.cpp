// rostest: trainer_node and policy_node started (as real processes) with bad parameters and bad
// checkpoints: a string where a number belongs, a missing required parameter, a truncated or
// bit-flipped checkpoint, a checkpoint of another observation layout. Each exits with status 1
// and a fatal message naming the parameter or file, and writes nothing. Then a trainer whose
// disk fills up while it saves: exit 1 with the reason, the previous checkpoint intact.
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "node_process.h"
#include "policy_test_checkpoints.h"

namespace fs = std::filesystem;

namespace {

const fs::path kDir = fs::temp_directory_path() / ("rcbc_bad_input_params_" + std::to_string(::getpid()));

std::string readAll(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Copies the trainer parameters the .test loaded into /trainer_base to /<name>, then applies
// `changes` (a value to set) and `removed` (names to delete).
void trainerParams(const std::string& name, const std::map<std::string, XmlRpc::XmlRpcValue>& changes,
                   const std::vector<std::string>& removed = {}) {
  XmlRpc::XmlRpcValue base;
  ASSERT_TRUE(ros::param::get("/trainer_base", base));
  ros::param::set("/" + name, base);
  ros::param::set("/" + name + "/checkpoint_dir", (kDir / name).string());
  for (const auto& [key, value] : changes) ros::param::set("/" + name + "/" + key, value);
  for (const auto& key : removed) ros::param::del("/" + name + "/" + key);
}

struct Outcome {
  int code = -1000;
  std::string output;
};

// Starts the node, expects it to end within 60 s.
Outcome runNode(const std::string& executable, const std::string& name, long file_size_limit = 0) {
  NodeProcess node(packageExecutable(executable), {"__name:=" + name}, (kDir / (name + ".log")).string(),
                   file_size_limit);
  const auto status = node.waitExit(60);
  Outcome out;
  out.output = node.output();
  if (status) out.code = exitCode(*status);
  return out;
}

void expectRefusal(const Outcome& o, const std::vector<std::string>& needles) {
  EXPECT_EQ(o.code, 1) << o.output;
  EXPECT_NE(o.output.find("FATAL"), std::string::npos) << o.output;
  for (const auto& n : needles)
    EXPECT_NE(o.output.find(n), std::string::npos) << "'" << n << "' in:\n" << o.output;
}

XmlRpc::XmlRpcValue str(const char* s) { return XmlRpc::XmlRpcValue(std::string(s)); }

// A TORCS-env checkpoint of another observation layout (28 values, e.g. one range finder less).
std::string writeOtherLayoutTorcsPolicy(const std::string& name) {
  rcbc::rl::ActorCriticConfig config;
  config.hidden_sizes = {8};
  rcbc::Rng rng(3);
  rcbc::rl::Policy policy(
      rcbc::envs::Space::box(Eigen::VectorXd::Constant(28, -1e9), Eigen::VectorXd::Constant(28, 1e9)),
      rcbc::envs::Space::box(Eigen::Vector3d(-1, 0, 0), Eigen::Vector3d(1, 1, 1)), config, rng);
  rcbc::nn::Checkpoint cp;
  policy.save(cp, "policy/");
  cp.setMeta("env", "torcs");
  cp.setMeta("alpha", 0.8);
  const std::string path = (kDir / name).string();
  cp.save(path);
  return path;
}

}  // namespace

TEST(BadInputParameters, TrainerRefusesWrongTypesAndMissingRequiredParameters) {
  fs::create_directories(kDir);
  struct Case {
    std::string name;
    std::map<std::string, XmlRpc::XmlRpcValue> changes;
    std::vector<std::string> removed;
    std::vector<std::string> needles;
  };
  const std::vector<Case> cases = {
      {"t_iterations_string",
       {{"iterations", str("ten")}},
       {},
       {"parameter /t_iterations_string/iterations has the wrong type (expected an integer)"}},
      {"t_alpha_max_string",
       {{"alpha_max", str("one")}},
       {},
       {"parameter /t_alpha_max_string/alpha_max has the wrong type (expected a number)"}},
      {"t_trainer_alpha_string",
       {{"trainer/rcbc/alpha", str("high")}},
       {},
       {"parameter /t_trainer_alpha_string/trainer/rcbc/alpha", "high"}},
      {"t_tolerance_nan",
       {{"pairing_tolerance", XmlRpc::XmlRpcValue(std::nan(""))}},
       {},
       {"parameter /t_tolerance_nan/pairing_tolerance = nan is outside"}},
      {"t_no_checkpoint_dir",
       {},
       {"checkpoint_dir"},
       {"parameter /t_no_checkpoint_dir/checkpoint_dir is not set"}},
      {"t_no_demonstrations",
       {},
       {"demonstrations"},
       {"needs demonstrations", "/t_no_demonstrations/demonstrations"}},
      // The TORCS port under the name the user typed (train.launch port:=), before TORCS starts.
      {"t_port_low",
       {{"env", str("torcs")}, {"env_options/port", XmlRpc::XmlRpcValue(80)}},
       {},
       {"parameter /t_port_low/env_options/port (train.launch port:=) = '80': use a UDP port in "
        "1024..65535"}},
      {"t_port_partial",
       {{"env", str("torcs")}, {"env_options/port", str("39x1")}, {"num_workers", XmlRpc::XmlRpcValue(2)}},
       {},
       {"env_options/port (train.launch port:=) = '39x1'", "1024..65534 (the 2 workers use it"}},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    trainerParams(c.name, c.changes, c.removed);
    expectRefusal(runNode("trainer_node", c.name), c.needles);
    EXPECT_FALSE(fs::exists(kDir / c.name)) << "a refused start wrote its checkpoint directory";
  }
}

TEST(BadInputParameters, TrainerRefusesBadInitCheckpoints) {
  fs::create_directories(kDir);
  // A real Grid-World run's checkpoint, then damaged copies, and a pendulum one (another layout).
  trainerParams("t_source", {{"iterations", XmlRpc::XmlRpcValue(1)}, {"run_name", str("src")}});
  const Outcome made = runNode("trainer_node", "t_source");
  ASSERT_EQ(made.code, 0) << made.output;
  const fs::path good = kDir / "t_source" / "src.ckpt";
  ASSERT_TRUE(fs::exists(good));
  const std::string bytes = readAll(good);
  const fs::path cut = kDir / "cut.ckpt";
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  std::string flipped_bytes = bytes;
  flipped_bytes[flipped_bytes.size() / 2] ^= 0x04;
  const fs::path flipped = kDir / "flipped.ckpt";
  std::ofstream(flipped, std::ios::binary) << flipped_bytes;
  const std::string pendulum = writePendulumCheckpoint("pendulum_for_trainer.ckpt");

  struct Case {
    std::string name;
    std::string checkpoint;
    std::string mode;
    std::vector<std::string> needles;
  };
  const std::vector<Case> cases = {
      {"t_cut_resume", cut.string(), "resume", {"checkpoint '" + cut.string() + "': truncated"}},
      {"t_flipped_correct",
       flipped.string(),
       "correct",
       {"checkpoint '" + flipped.string() + "': checksum mismatch"}},
      {"t_layout_resume", pendulum, "resume", {pendulum, "does not match this trainer (env gridworld"}},
      {"t_layout_correct", pendulum, "correct", {pendulum, "other observation/action spaces than env"}},
      {"t_missing", (kDir / "none.ckpt").string(), "resume", {"init_checkpoint", "no such file"}},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    trainerParams(c.name,
                  {{"init_checkpoint", str(c.checkpoint.c_str())}, {"init_mode", str(c.mode.c_str())}});
    expectRefusal(runNode("trainer_node", c.name), c.needles);
    EXPECT_FALSE(fs::exists(kDir / c.name));
  }
  EXPECT_EQ(readAll(good), bytes);  // the source checkpoint is untouched by all of this
}

TEST(BadInputParameters, DiskFullDuringSaveKeepsThePreviousCheckpoint) {
  fs::create_directories(kDir);
  // A first run leaves a checkpoint; the resumed run's save cannot fit under half its size.
  trainerParams("t_full", {{"iterations", XmlRpc::XmlRpcValue(1)}, {"run_name", str("full")}});
  const Outcome first = runNode("trainer_node", "t_full");
  ASSERT_EQ(first.code, 0) << first.output;
  const fs::path latest = kDir / "t_full" / "full.ckpt";
  const std::string before = readAll(latest);
  ASSERT_GT(before.size(), 4096u);
  ros::param::set("/t_full/init_checkpoint", latest.string());
  ros::param::set("/t_full/init_mode", std::string("resume"));
  const Outcome full = runNode("trainer_node", "t_full", static_cast<long>(before.size() / 2));
  const fs::path iter2 = kDir / "t_full" / "full_iter000002.ckpt";
  expectRefusal(full, {"checkpoint '" + iter2.string() + "'", "File too large", "disk full",
                       "nothing was written under '" + iter2.string() + "'"});
  EXPECT_EQ(readAll(latest), before) << "the previous checkpoint changed";
  EXPECT_FALSE(fs::exists(iter2));
  for (const auto& entry : fs::directory_iterator(kDir / "t_full"))
    EXPECT_NE(entry.path().extension(), ".tmp") << entry.path();
  // And it still resumes from the intact checkpoint once there is room.
  const Outcome again = runNode("trainer_node", "t_full");
  EXPECT_EQ(again.code, 0) << again.output;
  EXPECT_NE(again.output.find("resumed from " + latest.string() + " at iteration 1"), std::string::npos)
      << again.output;
  EXPECT_TRUE(fs::exists(iter2));
}

TEST(BadInputParameters, PolicyRefusesWrongTypesMissingPolicyAndBadCheckpoints) {
  fs::create_directories(kDir);
  const std::string good = writeTorcsPolicy("good_torcs.ckpt", 0.8, false, 1);
  const std::string bytes = readAll(good);
  const fs::path cut = kDir / "policy_cut.ckpt";
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, 20);
  std::string flipped_bytes = bytes;
  flipped_bytes[100] ^= 0x01;
  const fs::path flipped = kDir / "policy_flipped.ckpt";
  std::ofstream(flipped, std::ios::binary) << flipped_bytes;
  const std::string layout = writeOtherLayoutTorcsPolicy("torcs_28.ckpt");

  struct Case {
    std::string name;
    std::map<std::string, XmlRpc::XmlRpcValue> params;
    std::vector<std::string> needles;
  };
  const std::vector<Case> cases = {
      {"p_no_policy", {}, {"parameter /p_no_policy/policy is not set"}},
      {"p_period_string",
       {{"policy", str(good.c_str())}, {"status_period", str("often")}},
       {"parameter /p_period_string/status_period has the wrong type (expected a number)"}},
      {"p_alpha_string",
       {{"policy", str(good.c_str())}, {"alpha", str("fast")}},
       {"parameter /p_alpha_string/alpha has the wrong type (expected a number)"}},
      {"p_library_string",
       {{"policy_library", str(good.c_str())}},
       {"parameter /p_library_string/policy_library must be a list"}},
      {"p_cut", {{"policy", str(cut.c_str())}}, {"checkpoint '" + cut.string() + "': truncated"}},
      {"p_flipped",
       {{"policy", str(flipped.c_str())}},
       {"checkpoint '" + flipped.string() + "': checksum mismatch"}},
      {"p_layout",
       {{"policy", str(layout.c_str())}},
       {"checkpoint " + layout + " does not fit the vehicle topics", "with 28 observation values",
        "29-value TorcsEnv observation"}},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    for (const auto& [key, value] : c.params) ros::param::set("/" + c.name + "/" + key, value);
    const Outcome o = runNode("policy_node", c.name);
    expectRefusal(o, c.needles);
  }
}

TEST(BadInputParameters, TrainerNodeCountsMujocoDivergencesAndGoesOn) {
  // A model MuJoCo cannot integrate under large actions (the cart motor without its control
  // limit, gear 1e9): the run completes and its CSV counts the diverged steps.
  fs::create_directories(kDir);
  std::ifstream in(RCBC_SOURCE_DIR "/config/mujoco/inverted_pendulum.xml");
  std::string xml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string from = "gear=\"100\" ctrllimited=\"true\" ctrlrange=\"-3 3\"";
  ASSERT_NE(xml.find(from), std::string::npos);
  xml.replace(xml.find(from), from.size(), "gear=\"1e9\" ctrllimited=\"false\"");
  const fs::path model = kDir / "unlimited_motor_pendulum.xml";
  std::ofstream(model) << xml;
  const std::string n = "/t_diverge/";
  ros::param::set(n + "env", std::string("inverted_pendulum"));
  ros::param::set(n + "env_options/model", model.string());
  ros::param::set(n + "algorithm", std::string("ppo"));
  ros::param::set(n + "trainer/seed", 4);
  ros::param::set(n + "trainer/policy/hidden_sizes", std::vector<int>{16});
  ros::param::set(n + "trainer/ppo/steps_per_iteration", 512);
  ros::param::set(n + "trainer/ppo/minibatch_size", 64);
  ros::param::set(n + "trainer/ppo/epochs", 2);
  ros::param::set(n + "iterations", 3);
  ros::param::set(n + "run_name", std::string("diverge"));
  ros::param::set(n + "checkpoint_dir", (kDir / "t_diverge").string());
  ros::param::set(n + "log_dir", (kDir / "t_diverge").string());
  const Outcome o = runNode("trainer_node", "t_diverge");
  ASSERT_EQ(o.code, 0) << o.output;
  std::ifstream csv(kDir / "t_diverge" / "diverge.csv");
  std::string header, row;
  ASSERT_TRUE(std::getline(csv, header));
  std::vector<std::string> names;
  std::stringstream hs(header);
  for (std::string c; std::getline(hs, c, ',');) names.push_back(c);
  const auto col = std::find(names.begin(), names.end(), "divergences") - names.begin();
  ASSERT_LT(col, static_cast<long>(names.size())) << header;
  int rows = 0, total = 0;
  while (std::getline(csv, row)) {
    std::vector<std::string> cells;
    std::stringstream rs(row);
    for (std::string c; std::getline(rs, c, ',');) cells.push_back(c);
    ASSERT_EQ(cells.size(), names.size()) << row;
    total += std::stoi(cells[col]);
    EXPECT_NE(cells[3], "nan") << "no episode finished: " << row;  // return
    ++rows;
  }
  EXPECT_EQ(rows, 3);
  EXPECT_GT(total, 0) << "the model did not diverge: the test provokes nothing";
  EXPECT_TRUE(fs::exists(kDir / "t_diverge" / "diverge.ckpt"));
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "bad_input_parameters_test");
  ros::AsyncSpinner spinner(1);
  spinner.start();
  const int rc = RUN_ALL_TESTS();
  fs::remove_all(kDir);
  return rc;
}
