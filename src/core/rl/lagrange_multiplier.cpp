#include "rcbc/rl/lagrange_multiplier.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "rcbc/nn/checkpoint.h"

namespace rcbc::rl {

MultiplierUpdate multiplierUpdateFromString(const std::string& name) {
  if (name == "gradient") return MultiplierUpdate::Gradient;
  if (name == "pid") return MultiplierUpdate::Pid;
  throw std::invalid_argument("unknown multiplier update '" + name + "' (choose gradient or pid)");
}

std::string toString(MultiplierUpdate update) { return update == MultiplierUpdate::Pid ? "pid" : "gradient"; }

LagrangeMultiplier::LagrangeMultiplier(int num_states, const LagrangeConfig& config) : config_(config) {
  if (num_states < 1) throw std::invalid_argument("LagrangeMultiplier: need at least one state");
  if (!(config.initial >= 0.0) || !std::isfinite(config.initial)) {
    throw std::invalid_argument("LagrangeMultiplier: initial lambda must be finite and >= 0");
  }
  lambda_.assign(num_states, config.initial);
  integral_.assign(num_states, 0.0);
  previous_error_.assign(num_states, 0.0);
}

double LagrangeMultiplier::value(int state) const {
  if (lambda_.size() == 1) return lambda_[0];
  if (state < 0 || state >= numStates()) {
    throw std::out_of_range("LagrangeMultiplier: state " + std::to_string(state) + " outside 0.." +
                            std::to_string(numStates() - 1));
  }
  return lambda_[state];
}

double LagrangeMultiplier::mean() const {
  double s = 0.0;
  for (double v : lambda_) s += v;
  return s / static_cast<double>(lambda_.size());
}

void LagrangeMultiplier::update(double constraint, int state) {
  if (lambda_.size() == 1) state = 0;
  if (state < 0 || state >= numStates()) {
    throw std::out_of_range("LagrangeMultiplier::update: state " + std::to_string(state) + " outside 0.." +
                            std::to_string(numStates() - 1));
  }
  if (!std::isfinite(constraint)) return;  // no estimate: keep lambda
  double& l = lambda_[state];
  if (config_.update == MultiplierUpdate::Gradient) {
    l = l - config_.learning_rate * constraint;
  } else {
    const double error = -constraint;  // > 0 while violated
    integral_[state] = std::max(0.0, integral_[state] + config_.ki * error);
    const double derivative = config_.kd * std::max(0.0, error - previous_error_[state]);
    previous_error_[state] = error;
    l = config_.initial + config_.kp * error + integral_[state] + derivative;
  }
  l = std::clamp(l, 0.0, config_.max_value);
}

void LagrangeMultiplier::update(const std::vector<double>& constraint, const std::vector<int>& count) {
  if (static_cast<int>(constraint.size()) != numStates() || static_cast<int>(count.size()) != numStates()) {
    throw std::invalid_argument("LagrangeMultiplier::update: expected " + std::to_string(numStates()) +
                                " per-state constraints and counts");
  }
  for (int s = 0; s < numStates(); ++s) {
    if (count[s] > 0) update(constraint[s], s);
  }
}

void LagrangeMultiplier::reset() {
  std::fill(lambda_.begin(), lambda_.end(), config_.initial);
  std::fill(integral_.begin(), integral_.end(), 0.0);
  std::fill(previous_error_.begin(), previous_error_.end(), 0.0);
}

void LagrangeMultiplier::save(nn::Checkpoint& checkpoint, const std::string& prefix) const {
  auto vec = [](const std::vector<double>& v) {
    return Eigen::Map<const Eigen::VectorXd>(v.data(), v.size());
  };
  checkpoint.addTensor(prefix + "lambda", vec(lambda_));
  checkpoint.addTensor(prefix + "integral", vec(integral_));
  checkpoint.addTensor(prefix + "previous_error", vec(previous_error_));
}

void LagrangeMultiplier::load(const nn::Checkpoint& checkpoint, const std::string& prefix) {
  auto read = [&](const std::string& name, std::vector<double>& out) {
    const nn::Tensor& t = checkpoint.tensor(prefix + name, numStates(), 1);
    out = t.data;
  };
  read("lambda", lambda_);
  read("integral", integral_);
  read("previous_error", previous_error_);
}

bool LagrangeMultiplier::loadIfSameSize(const nn::Checkpoint& checkpoint, const std::string& prefix) {
  if (!checkpoint.hasTensor(prefix + "lambda") || checkpoint.tensor(prefix + "lambda").rows != numStates())
    return false;
  load(checkpoint, prefix);
  return true;
}

}  // namespace rcbc::rl
