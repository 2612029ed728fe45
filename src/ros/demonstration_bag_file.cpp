#include "rcbc/ros/demonstration_bag_file.h"

#include <rosbag/exceptions.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace rcbc_ros {

void openDemonstrationBag(rosbag::Bag& bag, const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw std::runtime_error("demonstration bag " + path + ": no such file");
  if (fs::is_directory(path, ec))
    throw std::runtime_error("demonstration bag " + path +
                             ": is a directory, not a bag file; give the .bag file " + "(or a glob such as " +
                             (fs::path(path) / "*.bag").string() + ")");
  if (fs::file_size(path, ec) == 0 && !ec)
    throw std::runtime_error("demonstration bag " + path +
                             ": is empty (0 bytes): nothing was recorded into it; record it again");
  {
    std::ifstream in(path, std::ios::binary);
    std::string magic(13, '\0');
    in.read(magic.data(), static_cast<std::streamsize>(magic.size()));
    if (in.gcount() == static_cast<std::streamsize>(magic.size()) && magic.rfind("#ROSBAG V", 0) != 0)
      throw std::runtime_error("demonstration bag " + path +
                               ": is not a rosbag file (it does not start with '#ROSBAG V2.0'); give a bag "
                               "recorded with rosbag record or record_demo.launch");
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

std::string wrongMessageTypeMessage(const std::string& path, const std::string& topic,
                                    const std::string& data_type, const std::string& md5,
                                    const std::string& expected_type, const std::string& expected_md5) {
  if (data_type == expected_type)
    return "demonstration bag " + path + ": topic '" + topic + "' holds " + data_type +
           " of another definition (md5sum " + md5 + "; this build's " + expected_type + " has " +
           expected_md5 +
           "): it was recorded with another version of the message; record it again with this version, or "
           "migrate it with `rosbag fix`";
  return "demonstration bag " + path + ": topic '" + topic + "' holds " + data_type + ", expected " +
         expected_type;
}

std::string corruptDemonstrationBagMessage(const std::string& path, const std::string& what) {
  return "demonstration bag " + path + ": corrupt (" + what + "); try `rosbag reindex " + path +
         "` or record it again";
}

}  // namespace rcbc_ros
