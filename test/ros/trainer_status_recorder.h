#pragma once
// Records every rcbc/TrainingStatus of /trainer/status (for the trainer rostests).
#include <ros/ros.h>

#include <rcbc/TrainingStatus.h>

#include <functional>
#include <mutex>
#include <vector>

class TrainerStatusRecorder {
 public:
  explicit TrainerStatusRecorder(ros::NodeHandle& nh)
      : sub_(nh.subscribe("/trainer/status", 10000, &TrainerStatusRecorder::callback, this)) {}

  std::vector<rcbc::TrainingStatus> all() {
    std::lock_guard<std::mutex> lock(mutex_);
    return statuses_;
  }
  // Waits (wall time) until pred holds on the recorded statuses; false on timeout.
  bool waitFor(const std::function<bool(const std::vector<rcbc::TrainingStatus>&)>& pred, double timeout_s) {
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout_s);
    while (ros::WallTime::now() < end && ros::ok()) {
      if (pred(all())) return true;
      ros::WallDuration(0.005).sleep();
    }
    return pred(all());
  }
  unsigned lastIteration() {
    std::lock_guard<std::mutex> lock(mutex_);
    return statuses_.empty() ? 0 : statuses_.back().iteration;
  }

 private:
  void callback(const rcbc::TrainingStatus::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    statuses_.push_back(*msg);
  }
  std::mutex mutex_;
  std::vector<rcbc::TrainingStatus> statuses_;
  ros::Subscriber sub_;
};
