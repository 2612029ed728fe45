#pragma once
// Numerically stable logistic functions for scalar heads (GAIL's discriminator, the lambda network).
#include <cmath>

namespace rcbc::nn {

// log(1 + e^z) without overflow.
inline double softplus(double z) { return z > 0 ? z + std::log1p(std::exp(-z)) : std::log1p(std::exp(z)); }

// 1 / (1 + e^-z), the derivative of softplus.
inline double sigmoid(double z) {
  if (z >= 0) return 1.0 / (1.0 + std::exp(-z));
  const double e = std::exp(z);
  return e / (1.0 + e);
}

}  // namespace rcbc::nn
