#pragma once
// TorcsSession: one SCR link to a TORCS race and what keeps it going, shared by the training
// env (TorcsEnv) and the ROS bridge (TorcsBridge): the SCR client, the TORCS process when the
// session runs it (a TorcsLauncher), a receive that notices that process's death within
// death_check_s instead of after the whole timeout, and the relaunch policy (its own TORCS,
// or a callback for a server run elsewhere). Core only: no ROS. Not thread-safe.
#include <sys/types.h>

#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "rcbc/torcs/scr_client.h"
#include "rcbc/torcs/torcs_launcher.h"

namespace rcbc::torcs {

struct TorcsSessionConfig {
  ScrClientConfig client;  // host, port and timeouts of the SCR link
  // When set, the session runs its own TORCS with these options (one car), and the client
  // talks to 127.0.0.1:launch->base_port (overriding client.host and client.port).
  std::optional<TorcsLaunchOptions> launch;
  // Brings a fresh server up (e.g. another launcher's relaunch); when set, relaunch() calls
  // it instead of relaunching the own TORCS.
  std::function<void()> relaunch;
  // The own TORCS is looked at this often while receive() waits (s).
  double death_check_s = 0.1;
};

class TorcsSession {
 public:
  enum class Event {
    State,     // a fresh state
    Timeout,   // nothing within the timeout (the server runs, or is not ours to watch)
    Restart,   // ***restart***: connect() again
    Shutdown,  // ***shutdown***: the race is over (TORCS exits): relaunch()
    Died,      // our own TORCS ended: relaunch(); lastDeath() says how
  };

  // Throws TorcsLaunchError (bad launch options) or std::invalid_argument.
  explicit TorcsSession(TorcsSessionConfig config);
  ~TorcsSession();  // closes the client before stopping the own TORCS
  TorcsSession(const TorcsSession&) = delete;
  TorcsSession& operator=(const TorcsSession&) = delete;

  // Starts the own TORCS (no-op without one). Throws TorcsLaunchError naming what is missing.
  void start();
  // The SCR handshake (ScrClient::connect; throws ScrClientError).
  void connect();
  // Waits up to timeout_s for the next event; with an own TORCS, in slices of death_check_s
  // with a look at the process in between.
  Event receive(ScrState& state, double timeout_s);
  void sendAction(const ScrAction& action) { client_->sendAction(action); }
  // meta 1 and ***restart*** (ScrClient::requestRestart); false: only relaunch() helps.
  bool requestRestart(double timeout_s) { return client_->requestRestart(timeout_s); }

  // Whether relaunch() can bring a server up (an own TORCS or a relaunch callback).
  bool canRelaunch() const { return launcher_ != nullptr || static_cast<bool>(config_.relaunch); }
  // Closes the client and relaunches the server (throws std::logic_error when !canRelaunch()).
  void relaunch();
  // True while the own TORCS runs; true when there is none (nothing to watch).
  bool serverRunning();
  // "TORCS (torcs-bin, pid N) was killed by signal 9 (Killed)" after Event::Died, else "".
  const std::string& lastDeath() const { return last_death_; }

  ScrClient& client() { return *client_; }
  const ScrClient& client() const { return *client_; }
  TorcsLauncher* launcher() { return launcher_.get(); }
  const TorcsLauncher* launcher() const { return launcher_.get(); }
  int relaunches() const { return relaunches_; }
  // "host:port" of the SCR server.
  std::string where() const;

 private:
  TorcsSessionConfig config_;
  std::unique_ptr<TorcsLauncher> launcher_;  // declared first: outlives the client
  std::unique_ptr<ScrClient> client_;
  std::string last_death_;
  int relaunches_ = 0;
};

const char* toString(TorcsSession::Event event);

}  // namespace rcbc::torcs
