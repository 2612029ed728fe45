#pragma once
// UDP client for an SCR server (our TORCS module, or any stock SCR server).
//
// Lifecycle: connect() sends the init string every init_retry_interval_s until the server
// answers ***identified*** (bounded by handshake_timeout_s); then receive()/sendAction()
// alternate, one action per state (the synchronous mode of our server waits for it, the
// stock timed mode reuses the last action after 10 ms). A state whose (tick N) is not newer
// than the last one taken is stale (a late datagram of an earlier tick) and is dropped;
// states without a tick (stock servers) are all taken. Datagrams that do not parse are
// dropped and counted, never read as zeros. Errors throw ScrClientError; nothing calls exit().
#include <array>
#include <chrono>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "rcbc/torcs/scr_codec.h"

namespace rcbc::torcs {

class ScrClientError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ScrClientConfig {
  std::string host = "127.0.0.1";
  int port = 3001;  // SCR: 3001 + robot index
  std::string client_id = "SCR";
  std::array<double, kScrTrackSensors> track_angles_deg = defaultTrackSensorAngles();
  double handshake_timeout_s = 10.0;   // total time connect() tries
  double init_retry_interval_s = 1.0;  // the init string is resent this often
  double receive_timeout_s = 1.0;      // receive() waits this long for a fresh state
};

struct ScrClientStats {
  std::uint64_t states = 0;            // fresh states returned by receive()
  std::uint64_t timeouts = 0;          // receive() calls that ended without a state
  std::uint64_t stale_drops = 0;       // states dropped because their tick was not newer
  std::uint64_t parse_errors = 0;      // datagrams that looked like a state but did not parse
  std::uint64_t unknown_messages = 0;  // datagrams that were neither a state nor a control word
  std::uint64_t link_errors = 0;       // ICMP errors (e.g. nothing listening on the port)
  std::uint64_t init_attempts = 0;     // init strings sent
  std::uint64_t actions_sent = 0;
  std::string last_parse_error;  // message of the most recent parse error
};

class ScrClient {
 public:
  enum class Event {
    State,     // `state` holds a fresh state
    Timeout,   // nothing fresh within the timeout
    Restart,   // the server said ***restart***: call connect() again before the next episode
    Shutdown,  // the server said ***shutdown*** (race over)
  };

  explicit ScrClient(ScrClientConfig config);
  ~ScrClient();
  ScrClient(const ScrClient&) = delete;
  ScrClient& operator=(const ScrClient&) = delete;

  // Opens the socket (first time) and performs the handshake. Throws ScrClientError naming
  // host, port and attempts when the server does not identify the client in time. A state
  // that arrives instead of ***identified*** (a server that keeps the session) also counts
  // as identified and is returned by the next receive().
  void connect();
  bool connected() const { return identified_; }

  // Waits for the next fresh state, up to receive_timeout_s (or `timeout_s` when >= 0).
  Event receive(ScrState& state, double timeout_s = -1.0);
  // Sends one action (validated by formatAction: throws std::invalid_argument when
  // non-finite or out of range).
  void sendAction(const ScrAction& action);
  // Sends meta 1 and waits (up to timeout_s) for ***restart***, discarding states. Returns
  // false when the server did not confirm. Afterwards connect() must be called again.
  bool requestRestart(double timeout_s = 5.0);
  // Closes the socket. Safe to call twice; the destructor calls it.
  void close();

  const ScrClientStats& stats() const { return stats_; }
  const ScrClientConfig& config() const { return config_; }
  // Tick of the last state taken (has_tick states only); resets on connect().
  bool hasLastTick() const { return has_last_tick_; }
  std::uint64_t lastTick() const { return last_tick_; }

 private:
  void openSocket();
  void sendText(const std::string& text);
  // One datagram within the deadline: returns its length, or -1 on timeout.
  long receiveDatagram(std::chrono::steady_clock::time_point deadline);

  ScrClientConfig config_;
  int fd_ = -1;
  bool identified_ = false;
  bool has_last_tick_ = false;
  std::uint64_t last_tick_ = 0;
  bool pending_state_ = false;  // a state arrived during the handshake and sits in pending_
  std::string pending_;
  ScrState scratch_;    // parse target, copied out only when fresh
  std::string buffer_;  // receive buffer (fixed capacity, NUL-terminated)
  std::string send_buffer_;
  ScrClientStats stats_;
};

const char* toString(ScrClient::Event event);

}  // namespace rcbc::torcs
