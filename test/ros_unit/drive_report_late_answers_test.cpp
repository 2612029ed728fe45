// rcbc_drive_report on driving bags written with the rosbag C++ API: a lap tick whose applied
// steering is not the driver's answer to that tick's state (the answer came after the bridge's
// wait, so the previous command was applied) is counted as a late answer, in drives.csv and as
// a warning in report.md; a tick whose answer is missing from the bag is not counted (rosbag may
// have dropped it), and a bag without the driver's commands has no count ("n/a").
#include <gtest/gtest.h>
#include <rcbc/VehicleCommand.h>
#include <rcbc/VehicleState.h>
#include <rosbag/bag.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "../ros/node_process.h"
#include "../ros/vehicle_test_states.h"

namespace fs = std::filesystem;

namespace {

const fs::path kDir = fs::temp_directory_path() / ("rcbc_drive_report_late_" + std::to_string(::getpid()));
constexpr int kTicks = 300;
constexpr int kLapTicks = 250;  // the state after them reports the lap time

// A drive of kTicks ticks; the ticks in `late` got the previous tick's answer applied; the
// answers of the ticks in `dropped` are missing from the bag (as when rosbag drops messages).
void writeDrive(const fs::path& path, const std::set<int>& late, bool with_answers,
                const std::set<int>& dropped = {}) {
  rosbag::Bag bag(path.string(), rosbag::bagmode::Write);
  double previous_steering = 0.0;
  for (int k = 0; k < kTicks; ++k) {
    rcbc::VehicleState s = straightDriveState(k, 30.0);
    s.last_lap_time = k >= kLapTicks ? 5.0 : 0.0;
    bag.write("/vehicle/state", s.header.stamp, s);
    rcbc::VehicleCommand answer;
    answer.header = s.header;
    answer.steering = 0.001 * (k % 100) - 0.05;
    answer.throttle = 0.7;
    if (with_answers && !dropped.count(k)) bag.write("/vehicle/command", s.header.stamp, answer);
    rcbc::VehicleCommand applied = answer;
    if (late.count(k)) applied.steering = previous_steering;
    bag.write("/vehicle/applied_command", s.header.stamp, applied);
    previous_steering = answer.steering;
  }
}

std::string readAll(const fs::path& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// The value of `column` in drives.csv's row of drive `name`.
std::string drivesCsvValue(const fs::path& csv, const std::string& name, const std::string& column) {
  std::istringstream in(readAll(csv));
  auto split = [](const std::string& line) {
    std::vector<std::string> cells;
    std::stringstream s(line);
    for (std::string cell; std::getline(s, cell, ',');) cells.push_back(cell);
    return cells;
  };
  std::string line;
  std::getline(in, line);
  const auto header = split(line);
  const auto at = std::find(header.begin(), header.end(), column) - header.begin();
  while (std::getline(in, line)) {
    const auto cells = split(line);
    if (!cells.empty() && cells[0] == name && at < static_cast<long>(cells.size())) return cells[at];
  }
  return "(no such row or column)";
}

TEST(DriveReportLateAnswers, CountedInDrivesCsvAndReport) {
  fs::create_directories(kDir);
  writeDrive(kDir / "late.bag", {10, 11, 120}, true, {200, 201});  // not counted: no answer to compare
  writeDrive(kDir / "on_time.bag", {}, true);
  writeDrive(kDir / "unknown.bag", {10}, false);
  const fs::path out = kDir / "report";
  const ProcessOutcome r =
      runToEnd(packageExecutable("rcbc_drive_report"),
               {"--output", out.string(), "late=" + (kDir / "late.bag").string(),
                "on_time=" + (kDir / "on_time.bag").string(), "unknown=" + (kDir / "unknown.bag").string()},
               (kDir / "report.log").string(), 60);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(drivesCsvValue(out / "drives.csv", "late", "late_answers"), "3");
  EXPECT_EQ(drivesCsvValue(out / "drives.csv", "on_time", "late_answers"), "0");
  EXPECT_EQ(drivesCsvValue(out / "drives.csv", "unknown", "late_answers"), "n/a");
  EXPECT_EQ(drivesCsvValue(out / "drives.csv", "late", "lap_steps"), std::to_string(kLapTicks));
  const std::string report = readAll(out / "report.md");
  EXPECT_NE(report.find("3 of the 250 lap ticks of late were driven without the driver's answer"),
            std::string::npos)
      << report;
  EXPECT_EQ(report.find("lap ticks of on_time"), std::string::npos) << report;
  EXPECT_NE(r.output.find("warning: late: 3 of 250 lap ticks driven without the answer to their state"),
            std::string::npos)
      << r.output;
  fs::remove_all(kDir);
}

}  // namespace
