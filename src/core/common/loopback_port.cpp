#include "rcbc/common/loopback_port.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>

namespace rcbc {
namespace {
const char* typeName(int type) { return type == SOCK_DGRAM ? "UDP" : "TCP"; }

sockaddr_in loopback(int port) {
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  return addr;
}
}  // namespace

int freeLoopbackPort(int type) {
  const int fd = ::socket(AF_INET, type, 0);
  if (fd < 0)
    throw std::runtime_error(std::string("cannot open a ") + typeName(type) +
                             " socket to find a free port: " + std::strerror(errno));
  sockaddr_in addr = loopback(0);
  socklen_t len = sizeof addr;
  int port = -1;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0 &&
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) == 0)
    port = ntohs(addr.sin_port);
  ::close(fd);
  if (port <= 0)
    throw std::runtime_error(std::string("cannot find a free ") + typeName(type) + " port on 127.0.0.1");
  return port;
}

bool loopbackPortFree(int port, int type) {
  const int fd = ::socket(AF_INET, type, 0);
  if (fd < 0) return false;
  const sockaddr_in addr = loopback(port);
  const bool ok = ::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) == 0;
  ::close(fd);
  return ok;
}

}  // namespace rcbc
