// Writes the Grid-World demonstration bag from a move string (config/gridworld/demo_path.txt).
//   rosrun rcbc rcbc_gridworld_demo --layout config/gridworld/two_doors.txt \
//     --path config/gridworld/demo_path.txt --output bags/gridworld_demo.bag
#include <fstream>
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
    std::ifstream in(args["--path"]);
    if (!in) throw std::runtime_error("cannot open the move file " + args["--path"]);
    std::string line, moves;
    while (std::getline(in, line)) {
      if (!line.empty() && line[0] != '#') moves += line;
    }
    rcbc::data::DemonstrationDataset demo(env.observationSpace().size, 1);
    rcbc::envs::Step step;
    rcbc::Rng rng(0);
    env.reset(rng, step);
    double total = 0;
    for (int a : rcbc::envs::GridWorld::parseMoves(moves)) {
      const Eigen::VectorXd observation = step.observation;
      env.step(Eigen::VectorXd::Constant(1, a), step);
      total += step.reward;
      demo.add(observation, Eigen::VectorXd::Constant(1, a), step.reward, step.done());
      if (step.done()) break;
    }
    if (!step.terminated) throw std::runtime_error("the moves in " + args["--path"] + " do not reach a goal");
    rcbc_ros::writeTransitionBag(args["--output"], demo);
    std::cout << "wrote " << demo.size() << " transitions (return " << total << ", ends at ("
              << env.position().x << "," << env.position().y << ")) to " << args["--output"] << "\n";
  } catch (const std::exception& e) {
    std::cerr << "rcbc_gridworld_demo: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
