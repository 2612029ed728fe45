#include "rcbc/torcs/scr_client.h"

#include <arpa/inet.h>
#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <thread>

namespace rcbc::torcs {
namespace {

using Clock = std::chrono::steady_clock;

// Larger than any UDP payload, so a datagram is never truncated silently.
constexpr std::size_t kBufferSize = 65536;

Clock::time_point after(double seconds) {
  return Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
}

std::string where(const ScrClientConfig& c) { return c.host + ":" + std::to_string(c.port); }

}  // namespace

const char* toString(ScrClient::Event event) {
  switch (event) {
    case ScrClient::Event::State:
      return "state";
    case ScrClient::Event::Timeout:
      return "timeout";
    case ScrClient::Event::Restart:
      return "restart";
    case ScrClient::Event::Shutdown:
      return "shutdown";
  }
  return "unknown";
}

ScrClient::ScrClient(ScrClientConfig config) : config_(std::move(config)) {
  if (config_.port <= 0 || config_.port > 65535)
    throw std::invalid_argument("ScrClient: port " + std::to_string(config_.port) + " is not in 1..65535");
  if (!(config_.handshake_timeout_s > 0.0) || !(config_.init_retry_interval_s > 0.0) ||
      !(config_.receive_timeout_s >= 0.0))
    throw std::invalid_argument(
        "ScrClient: handshake_timeout_s and init_retry_interval_s must be > 0, receive_timeout_s >= 0");
  formatInit(config_.track_angles_deg, config_.client_id);  // validates angles and id now
  buffer_.resize(kBufferSize);
  send_buffer_.reserve(256);
}

ScrClient::~ScrClient() { close(); }

void ScrClient::openSocket() {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* res = nullptr;
  const std::string port = std::to_string(config_.port);
  const int rc = ::getaddrinfo(config_.host.c_str(), port.c_str(), &hints, &res);
  if (rc != 0)
    throw ScrClientError("ScrClient: cannot resolve host '" + config_.host + "': " + ::gai_strerror(rc));
  std::string last_error = "no address";
  for (addrinfo* ai = res; ai; ai = ai->ai_next) {
    const int fd = ::socket(ai->ai_family, ai->ai_socktype | SOCK_CLOEXEC, ai->ai_protocol);
    if (fd < 0) {
      last_error = std::strerror(errno);
      continue;
    }
    // A connected UDP socket only hears the server and reports ICMP "port unreachable".
    if (::connect(fd, ai->ai_addr, ai->ai_addrlen) == 0) {
      fd_ = fd;
      break;
    }
    last_error = std::strerror(errno);
    ::close(fd);
  }
  ::freeaddrinfo(res);
  if (fd_ < 0)
    throw ScrClientError("ScrClient: cannot open a UDP socket to " + where(config_) + ": " + last_error);
}

void ScrClient::close() {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
  identified_ = false;
  pending_state_ = false;
}

void ScrClient::sendText(const std::string& text) {
  if (fd_ < 0) throw ScrClientError("ScrClient: not connected to " + where(config_) + " (call connect())");
  while (true) {
    const ssize_t n = ::send(fd_, text.data(), text.size(), 0);
    if (n >= 0) return;
    if (errno == EINTR) continue;
    // A queued ICMP error from an earlier datagram: the server is not (yet) listening.
    if (errno == ECONNREFUSED) {
      ++stats_.link_errors;
      return;
    }
    throw ScrClientError("ScrClient: send to " + where(config_) + " failed: " + std::strerror(errno));
  }
}

long ScrClient::receiveDatagram(Clock::time_point deadline) {
  // poll() first, then one recv(): in the synchronous loop the answer is never there yet
  // when we start waiting, so trying recv() first would only add a failing system call.
  while (true) {
    const auto left = deadline - Clock::now();
    // poll() counts milliseconds: round up so a sub-millisecond wait does not spin.
    const long long ms =
        left <= Clock::duration::zero() ? 0 : std::chrono::ceil<std::chrono::milliseconds>(left).count();
    pollfd p{fd_, POLLIN, 0};
    const int rc = ::poll(&p, 1, static_cast<int>(std::min<long long>(ms, 1 << 30)));
    if (rc < 0) {
      if (errno == EINTR) continue;
      throw ScrClientError("ScrClient: poll on the socket to " + where(config_) +
                           " failed: " + std::strerror(errno));
    }
    if (rc == 0) {
      if (Clock::now() >= deadline) return -1;
      continue;
    }
    const ssize_t n = ::recv(fd_, buffer_.data(), buffer_.size() - 1, MSG_DONTWAIT);
    if (n >= 0) {
      buffer_[static_cast<std::size_t>(n)] = '\0';
      return static_cast<long>(n);
    }
    if (errno == EINTR || errno == EAGAIN || errno == EWOULDBLOCK) continue;
    if (errno != ECONNREFUSED)
      throw ScrClientError("ScrClient: receive from " + where(config_) + " failed: " + std::strerror(errno));
    // Nothing listens on the port right now (server starting or gone): wait a little
    // instead of spinning, then keep listening until the deadline.
    ++stats_.link_errors;
    const auto pause = std::min<Clock::duration>(std::chrono::milliseconds(10), deadline - Clock::now());
    if (pause > Clock::duration::zero()) std::this_thread::sleep_for(pause);
    if (Clock::now() >= deadline) return -1;
  }
}

void ScrClient::connect() {
  if (fd_ < 0) openSocket();
  identified_ = false;
  pending_state_ = false;
  has_last_tick_ = false;
  const std::string init = formatInit(config_.track_angles_deg, config_.client_id);
  const auto deadline = after(config_.handshake_timeout_s);
  std::uint64_t attempts = 0;
  while (Clock::now() < deadline) {
    sendText(init);
    ++attempts;
    ++stats_.init_attempts;
    const auto retry_at = std::min(deadline, after(config_.init_retry_interval_s));
    while (true) {
      const long n = receiveDatagram(retry_at);
      if (n < 0) break;
      const std::string_view text(buffer_.data(), static_cast<std::size_t>(n));
      const ScrMessageKind kind = classifyMessage(text);
      if (kind == ScrMessageKind::Identified) {
        identified_ = true;
        return;
      }
      if (kind == ScrMessageKind::State) {
        // A server that kept the session after a restart goes straight on with states.
        pending_.assign(text);
        pending_state_ = true;
        identified_ = true;
        return;
      }
      // ***restart*** / ***shutdown*** left over from the previous episode: ignore.
      if (kind == ScrMessageKind::Unknown) ++stats_.unknown_messages;
    }
  }
  throw ScrClientError("ScrClient: the SCR server at " + where(config_) + " did not answer " +
                       std::to_string(attempts) + " init string(s) within " +
                       std::to_string(config_.handshake_timeout_s) +
                       " s; is TORCS running with an SCR robot listening on that port?");
}

ScrClient::Event ScrClient::receive(ScrState& state, double timeout_s) {
  if (fd_ < 0) throw ScrClientError("ScrClient: not connected to " + where(config_) + " (call connect())");
  const auto deadline = after(timeout_s >= 0.0 ? timeout_s : config_.receive_timeout_s);
  while (true) {
    std::string_view text;
    if (pending_state_) {
      pending_state_ = false;
      text = pending_;
    } else {
      const long n = receiveDatagram(deadline);
      if (n < 0) {
        ++stats_.timeouts;
        return Event::Timeout;
      }
      text = std::string_view(buffer_.data(), static_cast<std::size_t>(n));
    }
    switch (classifyMessage(text)) {
      case ScrMessageKind::State: {
        // Parse into scratch so a bad or stale datagram never clobbers the caller's state.
        const ScrParseStatus st = parseState(text, scratch_);
        if (!st) {
          ++stats_.parse_errors;
          stats_.last_parse_error = st.message;
          continue;
        }
        if (scratch_.has_tick) {
          if (has_last_tick_ && scratch_.tick <= last_tick_) {
            ++stats_.stale_drops;
            continue;
          }
          has_last_tick_ = true;
          last_tick_ = scratch_.tick;
        }
        state = scratch_;
        ++stats_.states;
        return Event::State;
      }
      case ScrMessageKind::Restart:
        identified_ = false;
        return Event::Restart;
      case ScrMessageKind::Shutdown:
        identified_ = false;
        return Event::Shutdown;
      case ScrMessageKind::Identified:
        continue;  // a second answer to a resent init
      case ScrMessageKind::Unknown:
        ++stats_.unknown_messages;
        continue;
    }
  }
}

void ScrClient::sendAction(const ScrAction& action) {
  formatAction(action, send_buffer_);
  sendText(send_buffer_);
  ++stats_.actions_sent;
}

bool ScrClient::requestRestart(double timeout_s) {
  if (fd_ < 0) throw ScrClientError("ScrClient: not connected to " + where(config_) + " (call connect())");
  ScrAction restart;
  restart.meta = 1;
  sendAction(restart);
  const auto deadline = after(timeout_s);
  pending_state_ = false;
  while (true) {
    const long n = receiveDatagram(deadline);
    if (n < 0) return false;
    const ScrMessageKind kind =
        classifyMessage(std::string_view(buffer_.data(), static_cast<std::size_t>(n)));
    if (kind == ScrMessageKind::Restart) {
      identified_ = false;
      has_last_tick_ = false;
      return true;
    }
    if (kind == ScrMessageKind::Shutdown) {
      identified_ = false;
      return false;
    }
    // A state sent before our request was seen (timed mode) waits for an action: repeat.
    if (kind == ScrMessageKind::State) sendAction(restart);
  }
}

}  // namespace rcbc::torcs
