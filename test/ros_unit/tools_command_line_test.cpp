// The tools' command lines (CLI11): --help works for every tool, partial numbers such as "3x"
// and unknown options are refused with exit status 2 and a message naming them, and the
// remapping arguments roslaunch adds (__name:=...) are ignored. The real programs are run.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "../ros/node_process.h"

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
                                                                  {"rcbc_gridworld_demo", "--layout"}};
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

}  // namespace
