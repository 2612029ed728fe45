// The tools' command lines (CLI11): --help works for every tool, partial numbers such as "3x"
// and unknown options are refused with exit status 2 and a message naming them, and the
// remapping arguments roslaunch adds (__name:=...) are ignored. The real programs are run.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "../ros/node_process.h"
#include "rcbc/envs/torcs_env.h"
#include "rcbc/rl/actor_critic.h"

namespace fs = std::filesystem;

namespace {

const fs::path kDir = fs::temp_directory_path() / ("rcbc_tools_command_line_" + std::to_string(::getpid()));

using ToolRun = ProcessOutcome;

ToolRun runTool(const std::string& tool, const std::vector<std::string>& args) {
  fs::create_directories(kDir);
  static int count = 0;
  return runToEnd(packageExecutable(tool), args, (kDir / (tool + std::to_string(++count) + ".log")).string(),
                  60);
}

bool contains(const std::string& text, const std::string& needle) {
  return text.find(needle) != std::string::npos;
}

const std::string kExperiment = std::string(RCBC_SOURCE_DIR) + "/config/experiments/gridworld.yaml";
const std::string kDemo = std::string(RCBC_SOURCE_DIR) + "/config/experiments/inverted_pendulum_demo.yaml";

TEST(ToolsCommandLine, EveryToolAnswersHelp) {
  const std::vector<std::pair<std::string, std::string>> tools = {{"rcbc_experiment", "--iterations"},
                                                                  {"rcbc_record_demo", "--export-text"},
                                                                  {"rcbc_drive_report", "--episode-steps"},
                                                                  {"rcbc_gridworld_demo", "--layout"},
                                                                  {"rcbc_blend", "--alphas"},
                                                                  {"rcbc_evaluate", "--episodes"}};
  for (const auto& [tool, option] : tools) {
    SCOPED_TRACE(tool);
    const ToolRun r = runTool(tool, {"--help", "__name:=from_roslaunch"});
    EXPECT_EQ(r.code, 0) << r.output;
    EXPECT_TRUE(contains(r.output, "Usage: " + tool)) << r.output;
    EXPECT_TRUE(contains(r.output, option)) << r.output;
  }
}

TEST(ToolsCommandLine, PartialNumbersAreRefused) {
  struct Case {
    std::string tool;
    std::vector<std::string> args;
    std::string needle;
  };
  const std::vector<Case> cases = {
      {"rcbc_experiment", {kExperiment, "--iterations", "3x"}, "3x"},
      {"rcbc_experiment", {kExperiment, "--jobs", "2.5"}, "2.5"},
      {"rcbc_experiment", {kExperiment, "--seeds", "1,2x"}, "2x"},
      {"rcbc_experiment", {kExperiment, "--seeds", "1,-2"}, "-2"},
      // --output first: were a number taken after all, nothing is written into the package's bags/.
      {"rcbc_record_demo", {kDemo, "--output", (kDir / "demo.bag").string(), "--iterations", "3x"}, "3x"},
      {"rcbc_record_demo", {kDemo, "--output", (kDir / "demo.bag").string(), "--seed", "-1"}, "-1"},
      {"rcbc_drive_report",
       {"--output", (kDir / "report").string(), "--episode-steps", "40OO", "a=b.bag"},
       "40OO"},
      {"rcbc_drive_report",
       {"--output", (kDir / "report").string(), "--threshold", "1e5x", "a=b.bag"},
       "1e5x"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.tool + " " + c.args[c.args.size() - 2] + " " + c.args.back());
    const ToolRun r = runTool(c.tool, c.args);
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_TRUE(contains(r.output, c.needle)) << r.output;
    EXPECT_TRUE(contains(r.output, "--help")) << r.output;
  }
  EXPECT_FALSE(fs::exists(kDir / "report")) << "a refused command line wrote its output";
  EXPECT_FALSE(fs::exists(kDir / "demo.bag")) << "a refused command line wrote its output";
}

TEST(ToolsCommandLine, UnknownOptionsAndMissingArgumentsAreRefused) {
  ToolRun r = runTool("rcbc_gridworld_demo", {"--layuot", "x.txt"});
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "--layuot")) << r.output;
  r = runTool("rcbc_drive_report", {"--output", (kDir / "report").string()});
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "drives")) << r.output;
  r = runTool("rcbc_drive_report", {"--output", (kDir / "report").string(), "expert.bag"});
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "NAME=BAG")) << r.output;
  r = runTool("rcbc_experiment", {(kDir / "missing.yaml").string()});
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "missing.yaml")) << r.output;
}

TEST(ToolsCommandLine, ExperimentOutputThatCannotBeWrittenIsRefusedBeforeAnyRun) {
  fs::create_directories(kDir);
  const fs::path file = kDir / "a_file";
  std::ofstream(file) << "not a directory\n";
  const ToolRun r = runTool("rcbc_experiment", {kExperiment, "--output", (file / "results").string()});
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_TRUE(
      contains(r.output, "--output " + (file / "results").string() + ": cannot create it: Not a directory"))
      << r.output;
  EXPECT_FALSE(contains(r.output, "seed")) << "a run started:\n" << r.output;
}

TEST(ToolsCommandLine, ValidNumbersAreTaken) {
  // The Grid-World demonstration, written where the test says: the options reached the tool.
  const fs::path bag = kDir / "gridworld_demo.bag";
  const ToolRun r = runTool("rcbc_gridworld_demo",
                            {"--layout", std::string(RCBC_SOURCE_DIR) + "/config/gridworld/two_doors.txt",
                             "--path", std::string(RCBC_SOURCE_DIR) + "/config/gridworld/demo_path.txt",
                             "--output", bag.string(), "__name:=demo"});
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(fs::exists(bag)) << r.output;
  EXPECT_TRUE(contains(r.output, "wrote 19 transitions")) << r.output;
}

// rcbc_blend on the two TORCS fixtures: alpha 0 acts as the first, 1 as the second; what does
// not fit (an alpha-conditioned input, a truncated file) is refused by name and writes nothing.
TEST(ToolsCommandLine, BlendComposesTwoPoliciesAndRefusesWhatDoesNotFit) {
  fs::create_directories(kDir);
  const std::string data = std::string(RCBC_SOURCE_DIR) + "/test/data/";
  const std::string comfort = data + "torcs_comfort_policy.ckpt", speed = data + "torcs_speed_policy.ckpt";
  const fs::path out = kDir / "blend.ckpt";
  ToolRun r = runTool("rcbc_blend", {comfort, speed, "-o", out.string()});
  ASSERT_EQ(r.code, 0) << r.output;
  rcbc::rl::Policy blend = rcbc::rl::Policy::loadFile(out.string());
  const rcbc::rl::Policy a0 = rcbc::rl::Policy::loadFile(comfort), a1 = rcbc::rl::Policy::loadFile(speed);
  EXPECT_TRUE(blend.config().alpha_blend);
  // A typical observation: the comfort end's normaliser mean, which the speed end's normaliser
  // (another run's) must also see within its clip range for the fold to be exact.
  const Eigen::VectorXd obs = a0.normalizer().mean();
  const Eigen::ArrayXd z1 = (obs - a1.normalizer().mean()).array() /
                            (a1.normalizer().variance().array() + a1.normalizer().epsilon()).sqrt();
  ASSERT_LT(z1.abs().maxCoeff(), a1.normalizer().clip()) << "pick an observation inside both normalisers";
  blend.setAlpha(0.0);
  EXPECT_LT((blend.actDeterministic(obs) - a0.actDeterministic(obs)).norm(), 1e-4);
  blend.setAlpha(1.0);
  EXPECT_LT((blend.actDeterministic(obs) - a1.actDeterministic(obs)).norm(), 1e-4);
  EXPECT_GT((a0.actDeterministic(obs) - a1.actDeterministic(obs)).norm(), 1e-3);

  r = runTool("rcbc_blend", {out.string(), speed, "-o", (kDir / "again.ckpt").string()});
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, out.string() + " is alpha-conditioned")) << r.output;
  EXPECT_FALSE(fs::exists(kDir / "again.ckpt"));

  const fs::path truncated = kDir / "truncated.ckpt";
  {
    std::ifstream in(comfort, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(truncated, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  }
  r = runTool("rcbc_blend", {truncated.string(), speed, "-o", (kDir / "from_truncated.ckpt").string()});
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, truncated.string())) << r.output;
  EXPECT_FALSE(fs::exists(kDir / "from_truncated.ckpt"));
}

}  // namespace
