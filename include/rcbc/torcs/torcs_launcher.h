#pragma once
// TorcsLauncher: runs Debian's TORCS 1.3.7 (`torcs-bin`) with rcbc's SCR robot module
// (src/torcs_driver/, `rcbc_scr`) for one or more cars, in console mode (no display, far
// faster than real time) or with graphics, and watches and restarts the process.
//
// TORCS only loads robots from its lib and data dirs. Each launcher therefore builds its
// own run dir (a fresh temporary dir unless `run_dir` is given) holding
//   lib/    symlinks to every entry of the system lib dir, and lib/drivers/ with the
//           system drivers plus drivers/rcbc_scr -> the built module's directory;
//   data/   symlinks to the system data dir, and data/drivers/rcbc_scr/rcbc_scr.xml (the
//           module's robotdef and parameters: base port, sync/timed mode, timeout);
//   local/  TORCS's per-user dir (config/raceengine.xml etc., as setup_linux.sh copies);
//   race.xml (from config/torcs/race.xml.in), torcs.log (stdout and stderr of torcs-bin).
// and runs `torcs-bin -l local -L lib -D data [-r race.xml]` from data/ with
// LD_LIBRARY_PATH=<system lib dir>/lib. Instances with distinct base ports and run dirs
// run side by side.
//
// Where the module is looked for (the first directory holding drivers/rcbc_scr/rcbc_scr.so):
//   1. TorcsLaunchOptions::module_dir, if set, and nothing else;  2. $RCBC_TORCS_MODULE_DIR;
//   3. the build's output dir (compile definition RCBC_TORCS_MODULE_BUILD_DIR, set by
//      src/torcs_driver/CMakeLists.txt: <catkin devel>/lib/rcbc/torcs or <build>/torcs);
//   4. the install dir (RCBC_TORCS_MODULE_INSTALL_DIR, <prefix>/lib/rcbc/torcs);
//   5. <p>/lib/rcbc/torcs for every p in $CMAKE_PREFIX_PATH (sourced catkin workspaces).
// The templates (race.xml.in, rcbc_scr.xml.in) likewise: template_dir (alone, if set),
// $RCBC_TORCS_CONFIG_DIR, the source tree's config/torcs, <prefix>/share/rcbc/config/torcs,
// $CMAKE_PREFIX_PATH.
//
// Graphics mode: TORCS 1.3.7 cannot start a race with graphics from the command line, so
// the launcher writes the race as the local Quick Race (local/config/raceman/quickrace.xml)
// and starts the menu; choose Race > Quick Race > New Race. Needs $DISPLAY. (Tried under
// Xvfb: the menu comes up; no race has been driven with graphics by the tests.)
//
// Restarts: an SCR client's `(meta 1)` restarts the race inside the same process in a few
// milliseconds (src/torcs_driver/README.md); relaunch() is for a dead or stuck process, or
// after the race's real end (***shutdown***, torcs-bin exits).
//
// Not thread-safe; one launcher per TORCS process. Core only: no ROS.
#include <sys/types.h>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace rcbc::torcs {

class TorcsLaunchError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct TorcsLaunchOptions {
  std::string track_name = "g-track-1";  // a directory under <data>/tracks/<category>/
  std::string track_category = "road";   // road, oval, dirt
  int laps = 20;                         // the race (and torcs-bin) ends after these laps
  int cars = 1;                          // rcbc_scr cars, robot idx 0 .. cars-1 (at most 10)
  std::string car_model = "car1-trb1";   // SCR's reference car (steer lock 0.366519 rad)
  // Stock robots racing too: (module, idx), e.g. {"bt", 0}.
  std::vector<std::pair<std::string, int>> opponents;
  int base_port = 3001;     // car idx i listens on UDP base_port + i
  bool synchronous = true;  // TORCS waits for every action (see README); false: stock timed
  // Synchronous only while the client answers within client_timeout_s: after that TORCS
  // carries on in timed mode (10 ms a tick, the last action reused) until a client
  // identifies again. A client pausing longer (e.g. for a learning update) must raise it.
  double client_timeout_s = 1.0;
  // Nothing from the client for this long (either mode): the race ends, torcs-bin exits and
  // frees its ports. 0: never.
  double client_gone_s = 30.0;
  // false (stock): out-of-range values are clamped, unknown keys ignored, a focus outside
  // +-90 means no focus reading; true: any of these brakes the car for that tick.
  bool strict_actions = false;
  // The child gets SIGTERM when the thread that called start() ends (PR_SET_PDEATHSIG), so
  // a crashed or killed owner leaves no torcs-bin behind holding its ports. Call start()
  // from a thread that lives as long as TORCS should, or turn this off.
  bool die_with_parent = true;
  // Runs torcs-bin on this CPU only (sched_setaffinity), -1: wherever the kernel likes. A
  // synchronous client on the same CPU hands each tick over without waking an idle CPU
  // (pinCallingThreadToCpu); see test/bench/torcs_steps.cpp.
  int cpu = -1;
  std::string bind_address = "127.0.0.1";
  bool graphics = false;      // false: console mode (-r), no display needed
  std::string run_dir;        // empty: a new dir under $TMPDIR (or /tmp)
  bool keep_run_dir = false;  // keep a temporary run dir after destruction
  std::string torcs_lib_dir = "/usr/lib/x86_64-linux-gnu/torcs";  // holds torcs-bin, lib/
  std::string torcs_data_dir = "/usr/share/games/torcs";
  std::string module_dir;    // see the search order above
  std::string template_dir;  // see the search order above

  // Throws TorcsLaunchError naming the offending option.
  void validate() const;
};

// How the last torcs-bin process ended.
struct TorcsExit {
  bool exited = false;  // normal exit, `code` valid
  int code = 0;
  bool signaled = false;  // killed, `signal` valid
  int signal = 0;
};

// Runs the calling thread on `cpu` only (e.g. the SCR client of a TORCS launched with
// TorcsLaunchOptions::cpu). Throws TorcsLaunchError naming the CPU.
void pinCallingThreadToCpu(int cpu);

// "was killed by signal 9 (SIGKILL)", "exited with status 0", "ended".
std::string toString(const TorcsExit& exit);

class TorcsLauncher {
 public:
  explicit TorcsLauncher(TorcsLaunchOptions options);
  ~TorcsLauncher();  // stops torcs-bin; removes a temporary run dir
  TorcsLauncher(const TorcsLauncher&) = delete;
  TorcsLauncher& operator=(const TorcsLauncher&) = delete;

  // Builds the run dir and starts torcs-bin. Throws TorcsLaunchError with a message naming
  // what is missing (torcs-bin, the module, the track, a template) or busy (a UDP port).
  // The cars' servers accept clients once TORCS has loaded the race (tens of ms).
  void start();
  // True while torcs-bin runs (reaps it when it has ended; see lastExit()).
  bool isRunning();
  // Waits up to timeout_s for torcs-bin to end; true if it has.
  bool waitForExit(double timeout_s);
  // SIGTERM, then SIGKILL after grace_s; returns once the process is reaped. No-op if
  // not running.
  void stop(double grace_s = 2.0);
  // stop() and start() again with the same options and run dir.
  void relaunch();

  pid_t pid() const { return pid_; }
  const TorcsExit& lastExit() const { return last_exit_; }
  int launches() const { return launches_; }
  int port(int car) const { return options_.base_port + car; }
  const TorcsLaunchOptions& options() const { return options_; }
  const std::string& runDir() const { return run_dir_; }
  std::string logPath() const { return run_dir_ + "/torcs.log"; }
  // The last `bytes` of torcs.log (for error messages).
  std::string logTail(std::size_t bytes = 2000) const;

  // The directory holding drivers/rcbc_scr/rcbc_scr.so (search order above); throws
  // TorcsLaunchError listing the places searched.
  static std::string findModuleDir(const std::string& preferred = "");
  static std::string findTemplateDir(const std::string& preferred = "");

 private:
  void prepareRunDir();
  void writeRaceFiles();
  void checkPortsFree() const;
  void reap(int status);

  TorcsLaunchOptions options_;
  std::string run_dir_;
  bool own_run_dir_ = false;
  std::string module_dir_, template_dir_;
  pid_t pid_ = -1;
  TorcsExit last_exit_;
  int launches_ = 0;
};

}  // namespace rcbc::torcs
