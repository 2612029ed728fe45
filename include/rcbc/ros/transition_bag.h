#pragma once
// Demonstrations stored as rcbc/Transition messages in a rosbag (Grid-World, MuJoCo).
#include <string>

#include "rcbc/data/demonstration_dataset.h"

namespace rcbc_ros {

constexpr const char* kDefaultTransitionTopic = "demonstration";

// What reading a bag kept and skipped, for the caller to report.
struct BagReadReport {
  int messages = 0;  // Transition messages seen on the topic
  int kept = 0;      // pairs added to the dataset
  int skipped = 0;   // messages rejected (wrong sizes, non-finite values)
  std::string first_skip_reason;
};

// Reads every Transition on `topic` (recorded as "/demonstration" by rosbag record or as
// "demonstration" by Bag::write: either form matches). Throws std::runtime_error naming the file for a
// missing, corrupt or unindexed bag (with the `rosbag reindex` hint), a bag without that topic, or a topic of
// another type. Messages whose sizes disagree with the first message, or that hold non-finite numbers, are
// skipped and counted in the report.
rcbc::data::DemonstrationDataset readTransitionBag(const std::string& path,
                                                   const std::string& topic = kDefaultTransitionTopic,
                                                   BagReadReport* report = nullptr);

// Writes the dataset as one Transition per pair (stamps 1 ms apart from t = 1 s) to `path`,
// through a temporary file renamed at the end so a failed write never leaves half a bag.
void writeTransitionBag(const std::string& path, const rcbc::data::DemonstrationDataset& dataset,
                        const std::string& topic = kDefaultTransitionTopic);

}  // namespace rcbc_ros
