#pragma once
// Ports on 127.0.0.1: the one home for "find a free port" (bridges, benchmarks and tests that
// start TORCS or a ROS master side by side without agreeing on ports).
#include <sys/socket.h>

namespace rcbc {

// A port nothing is bound to right now, the kernel's pick, for sockets of `type`
// (SOCK_DGRAM: UDP, SOCK_STREAM: TCP). Throws std::runtime_error naming the reason.
int freeLoopbackPort(int type);

// Whether `port` can be bound on 127.0.0.1 for sockets of `type` at this moment.
bool loopbackPortFree(int port, int type);

}  // namespace rcbc
