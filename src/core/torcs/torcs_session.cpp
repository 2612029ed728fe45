#include "rcbc/torcs/torcs_session.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

namespace rcbc::torcs {

TorcsSession::TorcsSession(TorcsSessionConfig config) : config_(std::move(config)) {
  if (!(config_.death_check_s > 0) || !std::isfinite(config_.death_check_s))
    throw std::invalid_argument("TorcsSession: death_check_s must be a positive number of seconds");
  if (config_.launch) {
    launcher_ = std::make_unique<TorcsLauncher>(*config_.launch);
    config_.client.host = "127.0.0.1";
    config_.client.port = launcher_->port(0);
  }
  client_ = std::make_unique<ScrClient>(config_.client);
}

TorcsSession::~TorcsSession() {
  client_->close();
  launcher_.reset();
}

void TorcsSession::start() {
  if (launcher_) launcher_->start();
}

void TorcsSession::connect() { client_->connect(); }

std::string TorcsSession::where() const {
  return config_.client.host + ":" + std::to_string(config_.client.port);
}

bool TorcsSession::serverRunning() { return !launcher_ || launcher_->isRunning(); }

TorcsSession::Event TorcsSession::receive(ScrState& state, double timeout_s) {
  auto fromClient = [](ScrClient::Event e) {
    switch (e) {
      case ScrClient::Event::State:
        return Event::State;
      case ScrClient::Event::Timeout:
        return Event::Timeout;
      case ScrClient::Event::Restart:
        return Event::Restart;
      case ScrClient::Event::Shutdown:
        return Event::Shutdown;
    }
    return Event::Timeout;
  };
  if (!launcher_) return fromClient(client_->receive(state, timeout_s));
  // Our own TORCS: wait in short slices and look at the process in between, so a killed
  // torcs-bin is noticed at once instead of after the whole timeout.
  using Clock = std::chrono::steady_clock;
  const auto deadline = Clock::now() + std::chrono::duration<double>(std::max(timeout_s, 0.0));
  while (true) {
    const double left = std::chrono::duration<double>(deadline - Clock::now()).count();
    const Event e = fromClient(client_->receive(state, std::clamp(left, 0.0, config_.death_check_s)));
    if (e != Event::Timeout) return e;
    const pid_t pid = launcher_->pid();  // isRunning() forgets it once the process is reaped
    if (!launcher_->isRunning()) {
      last_death_ = "TORCS (torcs-bin, pid " + std::to_string(pid) + ") " + toString(launcher_->lastExit());
      return Event::Died;
    }
    if (left <= 0.0) return Event::Timeout;
  }
}

void TorcsSession::relaunch() {
  if (!canRelaunch())
    throw std::logic_error("TorcsSession: no TORCS of its own and no relaunch callback for the server at " +
                           where());
  client_->close();
  if (config_.relaunch)
    config_.relaunch();
  else
    launcher_->relaunch();
  ++relaunches_;
  last_death_.clear();
}

const char* toString(TorcsSession::Event event) {
  switch (event) {
    case TorcsSession::Event::State:
      return "state";
    case TorcsSession::Event::Timeout:
      return "timeout";
    case TorcsSession::Event::Restart:
      return "restart";
    case TorcsSession::Event::Shutdown:
      return "shutdown";
    case TorcsSession::Event::Died:
      return "TORCS died";
  }
  return "?";
}

}  // namespace rcbc::torcs
