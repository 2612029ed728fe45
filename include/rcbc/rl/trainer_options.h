#pragma once
// One home for "option name -> TrainerConfig field", so every front end (the YAML experiment
// runner, trainer_node's ROS parameters, command lines) sets a trainer the same way and
// rejects the same mistakes. Keys are dotted paths, e.g. "ppo.learning_rate", "rcbc.alpha",
// "policy.hidden_sizes" (a list: "64,64"), "algorithm" ("ppo", "rcbc", ...).
#include <string>
#include <vector>

#include "rcbc/rl/trainer.h"

namespace rcbc::rl {

// Sets one option. Throws std::invalid_argument naming the key for an unknown key, a value
// that does not parse, or one out of its range (e.g. a negative learning rate).
void setTrainerOption(TrainerConfig& config, const std::string& key, const std::string& value);

// Every key setTrainerOption accepts, for error messages and documentation.
const std::vector<std::string>& trainerOptionNames();

}  // namespace rcbc::rl
