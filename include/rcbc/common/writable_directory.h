#pragma once
// "Can this program write its output there?", asked before any work is done: the trainer's
// checkpoint and log directories, an experiment's output directory.
#include <string>

namespace rcbc {

// Creates and removes a probe file in `dir` (a missing `dir` and its missing parents are created
// for the probe and removed again). Returns "" when that worked, else why not with the system's
// reason, e.g. "cannot create a file in it: Operation not permitted" or "cannot create it: Not a
// directory".
std::string directoryUnwritableReason(const std::string& dir);

}  // namespace rcbc
