#pragma once
// MasterWatch: notices a lost roscore, so a node exits and roslaunch's `respawn` can restart it.
//
// roscpp on its own retries a lost master forever: the node keeps running on its existing
// peer connections, can make no new ones, and nobody is told. A MasterWatch calls
// ros::master::check() every `period_s` of wall time on its own thread and callback queue (a
// busy node, e.g. a trainer in the middle of an iteration, still gets checked). After
// `failures` failed checks in a row the master counts as lost: the watch logs one ROS_FATAL
// naming the master URI and what the node does next, runs `on_lost` (if given) and then, unless
// `on_lost` takes over ending the node (Ending::ByCaller), calls ros::requestShutdown().
// The node's main() returns exitCode(): kExitCode when the master was lost.
//
// respawn and a lost roscore: a new roscore has none of the old one's parameters, so a node
// respawned by roslaunch would come back with its defaults (tried: the bridge came back on
// port 3001 with 3 laps). The message therefore asks for the launch file to be restarted;
// respawn is for a node that died while roscore lives (its parameters are still there).
//
// Each node creates one, after ros::init and its NodeHandles. The defaults (0.25 s, 2 checks)
// notice a lost master within ~0.5-0.75 s.
#include <atomic>
#include <functional>
#include <memory>
#include <string>

namespace rcbc_ros {

class MasterWatch {
 public:
  // The exit status of a node that stopped because roscore went away (1 is a start-up or
  // configuration error).
  static constexpr int kExitCode = 3;

  enum class Ending {
    Shutdown,  // the watch calls ros::requestShutdown() after on_lost
    ByCaller,  // on_lost (or whoever reads lost()) ends the node, e.g. after braking the car
  };

  // `node` names the node in the message; `what_next` says what it does about it (e.g.
  // "braking the car, then exiting"). on_lost runs once, on the watch's thread.
  explicit MasterWatch(std::string node, std::string what_next = "exiting",
                       std::function<void()> on_lost = {}, Ending ending = Ending::Shutdown,
                       double period_s = 0.25, int failures = 2);
  ~MasterWatch();
  MasterWatch(const MasterWatch&) = delete;
  MasterWatch& operator=(const MasterWatch&) = delete;

  bool lost() const { return lost_; }
  // kExitCode when the master was lost, else `otherwise`.
  int exitCode(int otherwise = 0) const { return lost_ ? kExitCode : otherwise; }
  // The message logged when the master was lost ("" before).
  std::string message() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::atomic<bool> lost_{false};
};

}  // namespace rcbc_ros
