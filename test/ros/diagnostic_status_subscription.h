#pragma once
// The statuses of one diagnostic task on /diagnostics (for the bridge's fault rostests).
#include <diagnostic_msgs/DiagnosticArray.h>
#include <ros/ros.h>

#include <functional>
#include <string>
#include <utility>

// Subscribes to /diagnostics; `on_status` gets every status whose name ends with `task`
// (diagnostic_updater names them "<node>: <task>", e.g. "/torcs_bridge: SCR link").
inline ros::Subscriber subscribeDiagnosticStatus(
    ros::NodeHandle& nh, const std::string& task,
    std::function<void(const diagnostic_msgs::DiagnosticStatus&)> on_status) {
  return nh.subscribe<diagnostic_msgs::DiagnosticArray>(
      "/diagnostics", 100,
      [task, on_status = std::move(on_status)](const diagnostic_msgs::DiagnosticArray::ConstPtr& a) {
        for (const auto& st : a->status)
          if (st.name.size() >= task.size() &&
              st.name.compare(st.name.size() - task.size(), task.size(), task) == 0)
            on_status(st);
      });
}
