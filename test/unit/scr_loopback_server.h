#pragma once
// A tiny SCR server on 127.0.0.1 (ephemeral UDP port) for the ScrClient and TorcsEnv tests:
// the test scripts what it sends and reads what the client sent. Loopback only.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <optional>
#include <stdexcept>
#include <string>

// A UDP socket on 127.0.0.1 (ephemeral port) that answers like an SCR server, driven by the test.
namespace rcbc::test {

class LoopbackServer {
 public:
  LoopbackServer() {
    fd_ = ::socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = 0;
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof(a)) != 0) throw std::runtime_error("bind");
    socklen_t len = sizeof(a);
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
  }
  ~LoopbackServer() { ::close(fd_); }
  int port() const { return port_; }

  // Next datagram from the client (remembering its address), or nullopt after timeout.
  std::optional<std::string> receive(double timeout_s = 2.0) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(timeout_s * 1000)) <= 0) return std::nullopt;
    char buf[4096];
    socklen_t len = sizeof(client_);
    const ssize_t n = ::recvfrom(fd_, buf, sizeof(buf), 0, reinterpret_cast<sockaddr*>(&client_), &len);
    if (n < 0) return std::nullopt;
    return std::string(buf, static_cast<std::size_t>(n));
  }
  void send(const std::string& text, bool with_nul = false) {
    ::sendto(fd_, text.data(), text.size() + (with_nul ? 1 : 0), 0, reinterpret_cast<sockaddr*>(&client_),
             sizeof(client_));
  }
  // Waits for an init string and answers ***identified***; returns the init text.
  std::string identify() {
    while (auto msg = receive()) {
      if (msg->find("(init") != std::string::npos) {
        send("***identified***", true);
        return *msg;
      }
    }
    return "";
  }

 private:
  int fd_ = -1;
  int port_ = 0;
  sockaddr_in client_{};
};

}  // namespace rcbc::test
