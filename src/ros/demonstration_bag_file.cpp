#include "rcbc/ros/demonstration_bag_file.h"

#include <rosbag/exceptions.h>

#include <filesystem>
#include <stdexcept>

namespace rcbc_ros {

void openDemonstrationBag(rosbag::Bag& bag, const std::string& path) {
  if (!std::filesystem::exists(path)) {
    throw std::runtime_error("demonstration bag " + path + ": no such file");
  }
  try {
    bag.open(path, rosbag::bagmode::Read);
  } catch (const rosbag::BagUnindexedException&) {
    throw std::runtime_error("demonstration bag " + path +
                             ": the bag is not indexed (a recorder was killed?); run `rosbag reindex " +
                             path + "` and try again");
  } catch (const rosbag::BagException& e) {
    throw std::runtime_error("demonstration bag " + path + ": cannot be read (" + e.what() +
                             "); if it was cut short, try `rosbag reindex " + path + "`");
  }
}

std::vector<std::string> demonstrationTopicForms(const std::string& topic) {
  if (topic.empty()) return {topic};
  if (topic[0] == '/') return {topic, topic.substr(1)};
  return {topic, "/" + topic};
}

std::string corruptDemonstrationBagMessage(const std::string& path, const std::string& what) {
  return "demonstration bag " + path + ": corrupt (" + what + "); try `rosbag reindex " + path +
         "` or record it again";
}

}  // namespace rcbc_ros
