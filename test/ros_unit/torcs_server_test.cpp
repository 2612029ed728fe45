// torcs_server, the program a user with their own SCR client runs: --help, a bad option,
// two instances in sync mode on consecutive ports that a stock client (a separate process,
// test/scripts/stock_scr_client.py) drives, and Ctrl-C stopping every TORCS it started.
// Needs no roscore.
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "rcbc/common/loopback_port.h"

namespace {

namespace fs = std::filesystem;

// torcs_server is built next to the test binaries (devel/lib/rcbc/).
std::string serverPath() {
  return (fs::read_symlink("/proc/self/exe").parent_path() / "torcs_server").string();
}

struct Output {
  std::string text;
  int status = -1;
};

Output run(const std::string& args) {
  Output out;
  FILE* p = ::popen((serverPath() + " " + args + " 2>&1").c_str(), "r");
  if (!p) return out;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.text.append(buf, n);
  out.status = ::pclose(p);
  return out;
}

bool processGone(pid_t pid) { return ::kill(pid, 0) != 0; }

}  // namespace

TEST(TorcsServer, HelpNamesEveryOption) {
  ASSERT_TRUE(fs::exists(serverPath())) << serverPath() << " is not built";
  const Output o = run("--help");
  EXPECT_EQ(o.status, 0) << o.text;
  for (const char* opt : {"--port", "--track", "--category", "--laps", "--mode", "--instances", "--episodes",
                          "--actions", "--client-timeout", "--client-gone", "--bind"})
    EXPECT_NE(o.text.find(opt), std::string::npos) << opt << " missing from:\n" << o.text;
  EXPECT_NE(o.text.find("timed"), std::string::npos);
  EXPECT_NE(o.text.find("reproducible"), std::string::npos);
}

TEST(TorcsServer, BadOptionsAreRefusedNamingTheOption) {
  Output o = run("--mode fast");
  EXPECT_NE(o.status, 0);
  EXPECT_NE(o.text.find("--mode"), std::string::npos) << o.text;
  o = run("--track no-such-track --port 29990");
  EXPECT_NE(o.status, 0);
  EXPECT_NE(o.text.find("no-such-track"), std::string::npos) << o.text;
}

TEST(TorcsServer, TwoInstancesOnConsecutivePortsDriveAndCtrlCStopsBoth) {
  if (::access("/usr/lib/x86_64-linux-gnu/torcs/torcs-bin", X_OK) != 0) GTEST_SKIP() << "TORCS not installed";
  std::mt19937 rng(static_cast<unsigned>(::getpid()));
  int port = 0;
  for (int attempt = 0; attempt < 50 && port == 0; ++attempt) {
    const int p = 26000 + static_cast<int>(rng() % 1500) * 10;
    if (rcbc::loopbackPortFree(p, SOCK_DGRAM) && rcbc::loopbackPortFree(p + 1, SOCK_DGRAM)) port = p;
  }
  ASSERT_NE(port, 0);
  int out[2];
  ASSERT_EQ(::pipe(out), 0);
  const pid_t server = ::fork();
  ASSERT_GE(server, 0);
  if (server == 0) {
    ::dup2(out[1], STDOUT_FILENO);
    ::dup2(out[1], STDERR_FILENO);
    ::close(out[0]);
    ::close(out[1]);
    const std::string p = std::to_string(port), exe = serverPath();
    ::execl(exe.c_str(), exe.c_str(), "--port", p.c_str(), "--instances", "2", "--mode", "sync", "--episodes",
            "0", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::close(out[1]);
  FILE* lines = ::fdopen(out[0], "r");
  std::string text;
  std::vector<pid_t> torcs;
  char line[1024];
  const std::regex instance("instance (\\d): SCR server on UDP 127\\.0\\.0\\.1:(\\d+) .*pid (\\d+)");
  while (std::fgets(line, sizeof line, lines)) {
    text += line;
    std::cmatch m;
    if (std::regex_search(line, m, instance)) {
      EXPECT_EQ(std::stoi(m[2]), port + std::stoi(m[1])) << line;
      torcs.push_back(static_cast<pid_t>(std::stoi(m[3])));
    }
    if (std::strstr(line, "waiting for SCR clients")) break;
  }
  ASSERT_EQ(torcs.size(), 2u) << text;
  EXPECT_NE(text.find("sync mode (reproducible"), std::string::npos) << text;

  // A stock client drives the second instance.
  FILE* client = ::popen(("/usr/bin/python3 " RCBC_SOURCE_DIR "/test/scripts/stock_scr_client.py --port " +
                          std::to_string(port + 1) + " --ticks 200 2>&1")
                             .c_str(),
                         "r");
  ASSERT_NE(client, nullptr);
  double last_speed = 0.0;
  std::string client_text;
  while (std::fgets(line, sizeof line, client)) {
    client_text += line;
    int tick;
    double speed, focus;
    if (std::sscanf(line, "tick %d speed_mps %lf focus %lf", &tick, &speed, &focus) == 3) last_speed = speed;
  }
  EXPECT_EQ(::pclose(client), 0) << client_text;
  EXPECT_GT(last_speed, 10.0) << client_text;

  // Ctrl-C: every TORCS it started stops, and so does torcs_server, cleanly.
  ASSERT_EQ(::kill(server, SIGINT), 0);
  int status = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(15);
  pid_t done = 0;
  while ((done = ::waitpid(server, &status, WNOHANG)) == 0 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  if (done == 0) {
    ::kill(server, SIGKILL);
    ::waitpid(server, &status, 0);
    FAIL() << "torcs_server did not stop on SIGINT within 15 s";
  }
  while (std::fgets(line, sizeof line, lines)) text += line;
  std::fclose(lines);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << text;
  EXPECT_NE(text.find("stopped 2 TORCS processes"), std::string::npos) << text;
  for (pid_t pid : torcs) EXPECT_TRUE(processGone(pid)) << "torcs-bin pid " << pid << " still runs";
  EXPECT_TRUE(rcbc::loopbackPortFree(port, SOCK_DGRAM));
  EXPECT_TRUE(rcbc::loopbackPortFree(port + 1, SOCK_DGRAM));
}
