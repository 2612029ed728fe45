#pragma once
// Numbers in messages, logs and CSV files, one way everywhere (fmt underneath): the shortest
// form with `significant` digits, like %g, but a NaN is "nan" whatever its sign bit (printf
// writes "-nan" for some) and infinities are "inf" / "-inf".
#include <string>

namespace rcbc {

std::string formatNumber(double value, int significant = 6);

// Fixed-point with `decimals` after the point ("12.50"); NaN and infinities as formatNumber.
std::string formatFixed(double value, int decimals);

}  // namespace rcbc
