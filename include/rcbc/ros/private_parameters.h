#pragma once
// Reading a node's private parameters once at start, failing fast with a message that names
// the parameter, its value and what is accepted (ETH ros_package_template style).
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>

#include <ros/node_handle.h>

namespace rcbc_ros {

// The value of `name` in `nh`, or `fallback` when it is not set. Throws
// std::invalid_argument when it is set with another type.
template <typename T>
T readParameter(const ros::NodeHandle& nh, const std::string& name, const T& fallback) {
  T value = fallback;
  if (nh.hasParam(name) && !nh.getParam(name, value)) {
    const char* expected = std::is_same_v<T, bool>                  ? "a boolean"
                           : std::is_same_v<T, int>                 ? "an integer"
                           : std::is_same_v<T, double>              ? "a number"
                           : std::is_same_v<T, std::vector<double>> ? "a list of numbers"
                                                                    : "a string";
    throw std::invalid_argument("parameter " + nh.resolveName(name) + " has the wrong type (expected " +
                                expected + ")");
  }
  return value;
}

// Throws std::invalid_argument unless lo <= value <= hi (NaN fails). `where` says where to
// fix it (e.g. the YAML file).
inline void requireInRange(const ros::NodeHandle& nh, const std::string& name, double value, double lo,
                           double hi, const std::string& unit = "", const std::string& where = "") {
  if (value >= lo && value <= hi) return;
  std::ostringstream os;
  os << "parameter " << nh.resolveName(name) << " = " << value << " is outside [" << lo << ", " << hi << "]";
  if (!unit.empty()) os << " " << unit;
  if (!where.empty()) os << "; fix it in " << where;
  throw std::invalid_argument(os.str());
}

// readParameter then requireInRange: `value` holds the default on entry and the checked
// parameter on return.
template <typename T>
void readInRange(const ros::NodeHandle& nh, const std::string& name, T& value, double lo, double hi,
                 const std::string& unit = "", const std::string& where = "") {
  value = readParameter(nh, name, value);
  requireInRange(nh, name, static_cast<double>(value), lo, hi, unit, where);
}

}  // namespace rcbc_ros
