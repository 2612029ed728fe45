#include "rcbc/ros/master_watch.h"

#include <mutex>
#include <sstream>
#include <stdexcept>

#include <ros/callback_queue.h>
#include <ros/ros.h>

namespace rcbc_ros {

struct MasterWatch::Impl {
  std::string node, what_next;
  std::function<void()> on_lost;
  Ending ending = Ending::Shutdown;
  double period_s = 0.25;
  int failures = 2;
  int failed = 0;
  ros::WallTime first_failure;
  mutable std::mutex mutex;
  std::string message;
  // Its own queue and spinner thread: the check must not wait behind the node's callbacks.
  ros::CallbackQueue queue;
  ros::NodeHandle nh;
  ros::WallTimer timer;
  std::unique_ptr<ros::AsyncSpinner> spinner;
};

MasterWatch::MasterWatch(std::string node, std::string what_next, std::function<void()> on_lost,
                         Ending ending, double period_s, int failures)
    : impl_(std::make_unique<Impl>()) {
  if (!(period_s > 0) || failures < 1)
    throw std::invalid_argument("MasterWatch: period_s must be > 0 and failures >= 1");
  Impl& m = *impl_;
  m.node = std::move(node);
  m.what_next = std::move(what_next);
  m.on_lost = std::move(on_lost);
  m.ending = ending;
  m.period_s = period_s;
  m.failures = failures;
  m.nh.setCallbackQueue(&m.queue);
  m.timer = m.nh.createWallTimer(ros::WallDuration(period_s), [this](const ros::WallTimerEvent&) {
    Impl& w = *impl_;
    if (lost_) return;
    if (ros::master::check()) {
      w.failed = 0;
      return;
    }
    if (w.failed++ == 0) w.first_failure = ros::WallTime::now();
    if (w.failed < w.failures) return;
    std::ostringstream os;
    os << w.node << ": roscore at " << ros::master::getURI() << " is gone (" << w.failed
       << " failed checks over " << (ros::WallTime::now() - w.first_failure).toSec() + w.period_s << " s); "
       << w.what_next << " with exit status " << kExitCode
       << ". A new roscore starts with an empty parameter server: restart the launch file (a node "
          "respawned alone would come back with its default parameters)";
    {
      std::lock_guard<std::mutex> lock(w.mutex);
      w.message = os.str();
    }
    lost_ = true;
    ROS_FATAL("%s", os.str().c_str());
    if (w.on_lost) w.on_lost();
    if (w.ending == Ending::Shutdown) ros::requestShutdown();
    w.timer.stop();
  });
  m.spinner = std::make_unique<ros::AsyncSpinner>(1, &m.queue);
  m.spinner->start();
}

MasterWatch::~MasterWatch() {
  impl_->timer.stop();
  impl_->spinner->stop();
}

std::string MasterWatch::message() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->message;
}

}  // namespace rcbc_ros
