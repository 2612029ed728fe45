#pragma once
// ~set_alpha requests for the alpha rostests: one call, and the trainer's refusals (the reply
// says why and what stays, and nothing changes: /trainer/alpha, the alpha and threshold of
// every later ~status).
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <rcbc/SetAlpha.h>

#include <sstream>
#include <string>
#include <vector>

#include "trainer_status_recorder.h"

// Calls `service` with `alpha`; a failed call is a test failure (the reply is then empty).
inline rcbc::SetAlpha callSetAlpha(const std::string& service, double alpha) {
  rcbc::SetAlpha srv;
  srv.request.alpha = alpha;
  EXPECT_TRUE(ros::service::call(service, srv)) << service;
  return srv;
}

struct RefusedAlpha {
  double alpha;
  const char* reason;  // part of the reply's message
};

// Each request is refused with its reason and "stays <current>", the reply's previous value is
// `current` and so is /trainer/alpha. Fatal failures return: wrap in ASSERT_NO_FATAL_FAILURE.
inline void expectTrainerRefuses(const std::vector<RefusedAlpha>& cases, double current) {
  std::ostringstream stays;
  stays << "stays " << current;
  for (const auto& c : cases) {
    rcbc::SetAlpha srv;
    srv.request.alpha = c.alpha;
    ASSERT_TRUE(ros::service::call("/trainer/set_alpha", srv));
    EXPECT_FALSE(srv.response.success) << c.alpha;
    EXPECT_DOUBLE_EQ(srv.response.previous, current) << c.alpha;
    EXPECT_NE(srv.response.message.find(c.reason), std::string::npos) << srv.response.message;
    EXPECT_NE(srv.response.message.find(stays.str()), std::string::npos) << srv.response.message;
    double param = 0;
    ASSERT_TRUE(ros::param::get("/trainer/alpha", param));
    EXPECT_DOUBLE_EQ(param, current);
  }
}

// Waits (up to timeout_s) for 3 more iterations, then every recorded ~status has `alpha` and
// `threshold`. Fatal failures return: wrap in ASSERT_NO_FATAL_FAILURE.
inline void expectStatusesKeep(TrainerStatusRecorder& recorder, double alpha, double threshold,
                               double timeout_s) {
  const unsigned after = recorder.lastIteration();
  ASSERT_TRUE(recorder.waitFor([&](const auto& s) { return s.back().iteration >= after + 3; }, timeout_s))
      << "training stopped after iteration " << recorder.lastIteration();
  for (const auto& s : recorder.all()) {
    EXPECT_DOUBLE_EQ(s.alpha, alpha) << "iteration " << s.iteration;
    EXPECT_DOUBLE_EQ(s.threshold, threshold) << "iteration " << s.iteration;
  }
}
