// The driving loop's nodes as nodelets, to load into one nodelet manager: a state then reaches
// the policy (or the expert) as a shared pointer, without a socket or serialization, and the
// command comes back the same way (launch/drive.launch nodelet:=true).
//   rcbc/TorcsBridgeNodelet   = torcs_bridge_node (its SCR loop on a thread of its own)
//   rcbc/PolicyNodelet        = policy_node
//   rcbc/ExpertDriverNodelet  = expert_driver_node
// Parameters, topics and services are those of the nodes (the nodelet's name is the node's).
#include <nodelet/nodelet.h>
#include <ros/ros.h>
#include <pluginlib/class_list_macros.hpp>

#include <memory>
#include <thread>

#include "rcbc/ros/expert_driver.h"
#include "rcbc/ros/policy_node.h"
#include "rcbc/ros/torcs_bridge.h"

namespace rcbc_ros {

class TorcsBridgeNodelet : public nodelet::Nodelet {
 public:
  ~TorcsBridgeNodelet() override {
    if (bridge_) bridge_->requestStop();
    if (loop_.joinable()) loop_.join();
    bridge_.reset();  // stops the TORCS it started
  }

 private:
  void onInit() override {
    // Multi-threaded handles: commands and ~restart are served while the loop runs.
    bridge_ = std::make_unique<TorcsBridge>(getMTNodeHandle(), getMTPrivateNodeHandle());
    loop_ = std::thread([this] {
      try {
        bridge_->run();
      } catch (const std::exception& e) {
        NODELET_FATAL("torcs_bridge: %s", e.what());
        ros::requestShutdown();
      }
    });
  }

  std::unique_ptr<TorcsBridge> bridge_;
  std::thread loop_;
};

// A node whose callbacks do all its work: single-threaded handles, so they run one at a time
// (as with ros::spin).
template <typename Node>
class CallbackNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    try {
      node_ = std::make_unique<Node>(getNodeHandle(), getPrivateNodeHandle());
    } catch (const std::exception& e) {
      NODELET_FATAL("%s: %s", getName().c_str(), e.what());
      ros::requestShutdown();
    }
  }
  std::unique_ptr<Node> node_;
};

class PolicyNodelet : public CallbackNodelet<PolicyNode> {};
class ExpertDriverNodelet : public CallbackNodelet<ExpertDriver> {};

}  // namespace rcbc_ros

PLUGINLIB_EXPORT_CLASS(rcbc_ros::TorcsBridgeNodelet, nodelet::Nodelet)
PLUGINLIB_EXPORT_CLASS(rcbc_ros::PolicyNodelet, nodelet::Nodelet)
PLUGINLIB_EXPORT_CLASS(rcbc_ros::ExpertDriverNodelet, nodelet::Nodelet)
