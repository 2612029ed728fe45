#pragma once
// What the tests that run the real TORCS share: whether it can run here, launch options on a
// free port, and reading its log.
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "rcbc/common/loopback_port.h"
#include "rcbc/torcs/torcs_launcher.h"

namespace rcbc::torcs::test {

inline bool haveTorcs() {
  if (::access("/usr/lib/x86_64-linux-gnu/torcs/torcs-bin", X_OK) != 0) return false;
  try {
    TorcsLauncher::findModuleDir();
    return true;
  } catch (const TorcsLaunchError&) {
#ifdef RCBC_TORCS_MODULE_BUILD_DIR
    return true;  // the module is part of this build: its absence is a failure, not a skip
#else
    return false;
#endif
  }
}

// Options (50 laps) on a base port that is free now, drawn from [first_port, first_port +
// 20000) in steps of 10 (ports are shared with other tests on the host).
inline TorcsLaunchOptions freeOptions(int first_port = 21000) {
  static std::mt19937 rng(static_cast<unsigned>(::getpid()) ^
                          static_cast<unsigned>(std::chrono::steady_clock::now().time_since_epoch().count()));
  TorcsLaunchOptions o;
  for (int attempt = 0; attempt < 50; ++attempt) {
    o.base_port = first_port + static_cast<int>(rng() % 2000) * 10;
    if (rcbc::loopbackPortFree(o.base_port, SOCK_DGRAM)) break;
  }
  o.laps = 50;
  return o;
}

inline std::string readAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace rcbc::torcs::test

#define REQUIRE_TORCS()                                                 \
  if (!rcbc::torcs::test::haveTorcs())                                  \
  GTEST_SKIP() << "TORCS or the rcbc_scr module is not available here " \
                  "(scripts/setup installs and builds both)"
