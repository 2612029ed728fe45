// Writes the Grid-World demonstration bag from a move string (config/gridworld/demo_path.txt).
//   rosrun rcbc rcbc_gridworld_demo --layout config/gridworld/two_doors.txt
//       --path config/gridworld/demo_path.txt --output bags/gridworld_demo.bag
#include <iostream>
#include <string>

#include "rcbc/envs/grid_world.h"
#include "rcbc/ros/transition_bag.h"
#include "rcbc/tools/command_line.h"

int main(int argc, char** argv) {
  CLI::App app{
      "Writes the Grid-World demonstration bag (rcbc/Transition on topic demonstration) from a layout "
      "and a move string.",
      "rcbc_gridworld_demo"};
  std::string layout = "config/gridworld/two_doors.txt", path = "config/gridworld/demo_path.txt",
              output = "bags/gridworld_demo.bag";
  app.add_option("--layout", layout, "Grid-World layout file")->capture_default_str();
  app.add_option("--path", path, "file with the demonstrated moves")->capture_default_str();
  app.add_option("--output", output, "bag to write")->capture_default_str();
  if (const int status = rcbc::tools::parseCommandLine(app, argc, argv); status >= 0) return status;
  try {
    rcbc::envs::GridWorld env(rcbc::envs::GridWorldLayout::fromFile(layout));
    const auto demo = rcbc::envs::demonstrateMoves(env, rcbc::envs::readMovesFile(path));
    double total = 0;
    for (double r : demo.rewards()) total += r;
    rcbc_ros::writeTransitionBag(output, demo);
    std::cout << "wrote " << demo.size() << " transitions (return " << total << ", ends at ("
              << env.position().x << "," << env.position().y << ")) to " << output << "\n";
  } catch (const std::exception& e) {
    std::cerr << "rcbc_gridworld_demo: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
