// Writes the Grid-World demonstration bag from a move string (config/gridworld/demo_path.txt).
//   rosrun rcbc rcbc_gridworld_demo --layout config/gridworld/two_doors.txt \
//     --path config/gridworld/demo_path.txt --output bags/gridworld_demo.bag
#include <iostream>
#include <map>

#include "rcbc/envs/grid_world.h"
#include "rcbc/ros/transition_bag.h"

int main(int argc, char** argv) {
  std::map<std::string, std::string> args{{"--layout", "config/gridworld/two_doors.txt"},
                                          {"--path", "config/gridworld/demo_path.txt"},
                                          {"--output", "bags/gridworld_demo.bag"}};
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!args.count(argv[i])) {
      std::cerr << "rcbc_gridworld_demo: unknown option " << argv[i] << " (use --layout, --path, --output)\n";
      return 2;
    }
    args[argv[i]] = argv[i + 1];
  }
  try {
    rcbc::envs::GridWorld env(rcbc::envs::GridWorldLayout::fromFile(args["--layout"]));
    const auto demo = rcbc::envs::demonstrateMoves(env, rcbc::envs::readMovesFile(args["--path"]));
    double total = 0;
    for (double r : demo.rewards()) total += r;
    rcbc_ros::writeTransitionBag(args["--output"], demo);
    std::cout << "wrote " << demo.size() << " transitions (return " << total << ", ends at ("
              << env.position().x << "," << env.position().y << ")) to " << args["--output"] << "\n";
  } catch (const std::exception& e) {
    std::cerr << "rcbc_gridworld_demo: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
