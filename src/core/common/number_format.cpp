#include "rcbc/common/number_format.h"

#include <fmt/format.h>

#include <cmath>

namespace rcbc {

namespace {

const char* notFinite(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  return nullptr;
}

}  // namespace

std::string formatNumber(double value, int significant) {
  if (const char* s = notFinite(value)) return s;
  return fmt::format("{:.{}g}", value, significant < 1 ? 1 : significant);
}

std::string formatFixed(double value, int decimals) {
  if (const char* s = notFinite(value)) return s;
  return fmt::format("{:.{}f}", value, decimals < 0 ? 0 : decimals);
}

}  // namespace rcbc
