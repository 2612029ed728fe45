// SPDX-License-Identifier: GPL-2.0-or-later
// rcbc_scr: a TORCS 1.3.7 robot module that speaks the SCR protocol (Simulated Car Racing
// championship, arXiv 1304.1672) over UDP, written for rcbc. GPL-2.0-or-later because it
// includes the TORCS headers; see LICENSE and README.md in this directory.
//
// Robot idx i (0..9) listens on UDP port base_port + i. Besides the stock server it offers
// a synchronous mode (TORCS waits for every action; a client silent for the client timeout
// is served in timed mode, one silent for longer ends the race), a tick counter and the car
// pose in every state, actions taken as the stock server takes them (clamped, unknown keys
// ignored; each kind logged once and counted) or strictly, bounded NUL-terminated datagrams,
// and no exit() on socket errors. Parameters: README.md ("Parameters").
#include <arpa/inet.h>
#include <dlfcn.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <car.h>
#include <raceman.h>
#include <robot.h>
#include <robottools.h>
#include <tgf.h>
#include <track.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "number_format.h"
#include "rcbc/torcs/scr_codec.h"
#include "track_strip.h"

namespace {

using rcbc::torcs::ScrAction;
using rcbc::torcs::ScrActionCorrection;
using rcbc::torcs::ScrActionCorrections;
using Clock = std::chrono::steady_clock;
using rcbc::torcs_driver::TrackStrip;
using rcbc::torcs_driver::Vec2;

constexpr int kMaxRobots = 10;
constexpr int kTrackSensors = rcbc::torcs::kScrTrackSensors;
constexpr int kOpponentSensors = rcbc::torcs::kScrOpponentSensors;
constexpr int kFocusSensors = rcbc::torcs::kScrFocusSensors;
constexpr double kSensorRange = 200.0;      // m, SCR 2010+ range finders and opponents
constexpr std::size_t kMaxDatagram = 1000;  // bytes, as the stock server and clients
constexpr double kPi = 3.14159265358979323846;

const char* const kRobotNames[kMaxRobots] = {"rcbc_scr 1", "rcbc_scr 2", "rcbc_scr 3", "rcbc_scr 4",
                                             "rcbc_scr 5", "rcbc_scr 6", "rcbc_scr 7", "rcbc_scr 8",
                                             "rcbc_scr 9", "rcbc_scr 10"};

void logLine(const char* fmt, ...) {
  char buf[512];
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  std::fprintf(stderr, "rcbc_scr: %s\n", buf);
}

// ---------------------------------------------------------------------------------------
// Parameters: drivers/rcbc_scr/rcbc_scr.xml (section "rcbc scr"), then the environment.
struct Params {
  int base_port = 3001;
  bool synchronous = true;
  bool strict_actions = false;     // true: any out-of-range value or unknown key brakes
  double client_timeout_s = 1.0;   // sync mode: no action this long, then serve in timed mode
  double client_gone_s = 30.0;     // no datagram from the client this long: end the race; 0 never
  double timed_timeout_s = 0.010;  // timed mode: stock 10 ms, then reuse the last action
  int spin_us = 0;                 // poll the socket this long before sleeping in recv
  std::string bind_address = "0.0.0.0";
  bool verbose = false;
};

double envNumber(const char* name, double fallback) {
  const char* v = std::getenv(name);
  if (!v || !*v) return fallback;
  char* end = nullptr;
  const double x = std::strtod(v, &end);
  if (end == v || *end != '\0' || !std::isfinite(x)) {
    logLine("ignoring %s='%s': not a number", name, v);
    return fallback;
  }
  return x;
}

Params loadParams() {
  Params p;
  std::string path = std::string(GetLocalDir()) + "drivers/rcbc_scr/rcbc_scr.xml";
  void* h = GfParmReadFile(path.c_str(), GFPARM_RMODE_STD);
  if (!h) {
    path = std::string(GetDataDir()) + "drivers/rcbc_scr/rcbc_scr.xml";
    h = GfParmReadFile(path.c_str(), GFPARM_RMODE_STD);
  }
  if (h) {
    const char* sect = "rcbc scr";
    p.base_port = static_cast<int>(GfParmGetNum(h, sect, "base port", nullptr, p.base_port));
    const std::string mode = GfParmGetStr(h, sect, "mode", "sync");
    p.synchronous = mode != "timed";
    p.strict_actions = std::string(GfParmGetStr(h, sect, "actions", "stock")) == "strict";
    p.client_timeout_s = GfParmGetNum(h, sect, "client timeout", nullptr, p.client_timeout_s);
    p.client_gone_s = GfParmGetNum(h, sect, "client gone", nullptr, p.client_gone_s);
    p.timed_timeout_s = GfParmGetNum(h, sect, "timed timeout", nullptr, p.timed_timeout_s);
    p.spin_us = static_cast<int>(GfParmGetNum(h, sect, "spin", nullptr, p.spin_us));
    p.bind_address = GfParmGetStr(h, sect, "bind address", p.bind_address.c_str());
    p.verbose = std::string(GfParmGetStr(h, sect, "verbose", "no")) == "yes";
    GfParmReleaseHandle(h);
  }
  p.base_port = static_cast<int>(envNumber("RCBC_SCR_BASE_PORT", p.base_port));
  if (const char* m = std::getenv("RCBC_SCR_MODE"); m && *m) {
    if (!std::strcmp(m, "sync") || !std::strcmp(m, "timed"))
      p.synchronous = !std::strcmp(m, "sync");
    else
      logLine("ignoring RCBC_SCR_MODE='%s': use sync or timed", m);
  }
  if (const char* m = std::getenv("RCBC_SCR_ACTIONS"); m && *m) {
    if (!std::strcmp(m, "stock") || !std::strcmp(m, "strict"))
      p.strict_actions = !std::strcmp(m, "strict");
    else
      logLine("ignoring RCBC_SCR_ACTIONS='%s': use stock or strict", m);
  }
  p.client_timeout_s = envNumber("RCBC_SCR_CLIENT_TIMEOUT", p.client_timeout_s);
  p.client_gone_s = envNumber("RCBC_SCR_CLIENT_GONE", p.client_gone_s);
  p.spin_us = std::min(std::max(static_cast<int>(envNumber("RCBC_SCR_SPIN_US", p.spin_us)), 0), 10000);
  if (const char* a = std::getenv("RCBC_SCR_BIND_ADDRESS"); a && *a) p.bind_address = a;
  if (p.base_port < 1 || p.base_port > 65535 - kMaxRobots) {
    logLine("base port %d out of range, using 3001", p.base_port);
    p.base_port = 3001;
  }
  if (!(p.client_timeout_s > 0)) p.client_timeout_s = 1.0;
  if (!(p.client_gone_s >= 0)) p.client_gone_s = 30.0;
  if (!(p.timed_timeout_s > 0)) p.timed_timeout_s = 0.010;
  return p;
}

// ---------------------------------------------------------------------------------------
// Track geometry: the main segments as a TrackStrip, subdivided so that an arc's chord
// departs from it by at most 1 cm.
struct TrackGeometry {
  TrackStrip strip;
  std::vector<int> seg_first_cell;  // by tTrackSeg::id
  std::vector<int> seg_cells;
  double length = 0.0;

  void build(tTrack* track) {
    strip.clear();
    seg_first_cell.assign(track->nseg, 0);
    seg_cells.assign(track->nseg, 1);
    length = track->length;
    tTrackSeg* first = track->seg;
    for (int i = 0; i < track->nseg && first->id != 0; ++i) first = first->next;
    tTrackSeg* seg = first;
    for (int i = 0; i < track->nseg; ++i, seg = seg->next) {
      const Vec2 sl{seg->vertex[TR_SL].x, seg->vertex[TR_SL].y};
      const Vec2 sr{seg->vertex[TR_SR].x, seg->vertex[TR_SR].y};
      if (seg->id < 0 || seg->id >= track->nseg) continue;
      seg_first_cell[seg->id] = strip.cellCount();
      if (seg->type == TR_STR) {
        strip.addCrossSection(sl, sr);
        seg_cells[seg->id] = 1;
        continue;
      }
      const Vec2 c{seg->center.x, seg->center.y};
      const Vec2 el{seg->vertex[TR_EL].x, seg->vertex[TR_EL].y};
      const Vec2 er{seg->vertex[TR_ER].x, seg->vertex[TR_ER].y};
      const double rl0 = std::hypot(sl.x - c.x, sl.y - c.y), rl1 = std::hypot(el.x - c.x, el.y - c.y);
      const double rr0 = std::hypot(sr.x - c.x, sr.y - c.y), rr1 = std::hypot(er.x - c.x, er.y - c.y);
      const double al = std::atan2(sl.y - c.y, sl.x - c.x), ar = std::atan2(sr.y - c.y, sr.x - c.x);
      const double sign = seg->type == TR_LFT ? 1.0 : -1.0;
      const double rmax = std::max(std::max(rl0, rl1), std::max(rr0, rr1));
      const double max_step = std::sqrt(8.0 * 0.01 / std::max(rmax, 1.0));  // sagitta <= 1 cm
      const int pieces = std::max(1, static_cast<int>(std::ceil(seg->arc / max_step)));
      for (int k = 0; k < pieces; ++k) {
        const double f = static_cast<double>(k) / pieces;
        const double rl = rl0 + (rl1 - rl0) * f, rr = rr0 + (rr1 - rr0) * f;
        const double dl = al + sign * seg->arc * f, dr = ar + sign * seg->arc * f;
        strip.addCrossSection({c.x + rl * std::cos(dl), c.y + rl * std::sin(dl)},
                              {c.x + rr * std::cos(dr), c.y + rr * std::sin(dr)});
      }
      seg_cells[seg->id] = pieces;
    }
  }

  // The strip cell under the car, -1 if none (off the racing surface).
  int cellOf(const tCarElt* car) const {
    const tTrackSeg* seg = car->_trkPos.seg;
    if (!seg || seg->id < 0 || seg->id >= static_cast<int>(seg_first_cell.size())) return -1;
    int guess = seg_first_cell[seg->id];
    const int n = seg_cells[seg->id];
    if (n > 1 && seg->arc > 0) {
      const int k = static_cast<int>(car->_trkPos.toStart / seg->arc * n);
      guess += std::min(std::max(k, 0), n - 1);
    }
    return strip.locate({car->_pos_X, car->_pos_Y}, guess);
  }
};

// ---------------------------------------------------------------------------------------
// One robot instance: its socket, client and per-race state.
struct Robot {
  int fd = -1;
  sockaddr_in client{};
  bool has_client = false;
  std::array<double, kTrackSensors> angles_deg = rcbc::torcs::defaultTrackSensorAngles();
  ScrAction last;  // the action applied at the previous tick
  std::uint64_t tick = 0;
  double prev_dist = -1.0, dist_raced = 0.0;
  std::uint64_t rejected = 0, timeouts = 0, socket_errors = 0;
  // Stock-compatible corrections, by kind (each kind is logged the first time).
  std::array<std::uint64_t, rcbc::torcs::kScrActionCorrectionKinds> corrected{};
  ScrActionCorrections corrections;  // scratch
  bool timed_fallback = false;       // sync mode, but the client timed out: served in timed mode
  Clock::time_point last_heard{};    // the client's latest datagram (or its identification)
  double rcvtimeo_s = -1.0;          // the socket's SO_RCVTIMEO, -1 unknown
  rcbc::torcs::ScrState state;       // the state being sent (reused)
  std::string out;                   // its text (reused)
};

Params g_params;
TrackGeometry g_geometry;
tTrack* g_track = nullptr;
Robot g_robots[kMaxRobots];
bool g_restart_requested = false;
bool g_end_requested = false;  // the race is ended because a client is gone

ScrAction safeAction(const ScrAction& last) {
  ScrAction a;
  a.brake = 1.0;
  a.throttle = 0.0;
  a.steering = 0.0;
  a.clutch = 0.0;
  a.gear = last.gear;
  a.focus_deg = last.focus_deg;
  return a;
}

void closeSocket(Robot& r) {
  if (r.fd >= 0) ::close(r.fd);
  r.fd = -1;
}

bool openSocket(int index, Robot& r) {
  closeSocket(r);
  r.fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (r.fd < 0) {
    logLine("robot %d: socket() failed: %s", index, std::strerror(errno));
    return false;
  }
  // No SO_REUSEADDR: UDP has no TIME_WAIT to skip, and with it a second server could bind
  // the same port and silently take half of the datagrams.
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(g_params.base_port + index));
  if (::inet_pton(AF_INET, g_params.bind_address.c_str(), &addr.sin_addr) != 1) {
    logLine("robot %d: bad bind address '%s', using 0.0.0.0", index, g_params.bind_address.c_str());
    addr.sin_addr.s_addr = htonl(INADDR_ANY);
  }
  if (::bind(r.fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) {
    logLine("robot %d: cannot bind UDP port %d: %s", index, g_params.base_port + index, std::strerror(errno));
    closeSocket(r);
    return false;
  }
  return true;
}

void sendText(int index, Robot& r, const char* text, std::size_t len) {
  if (r.fd < 0 || !r.has_client) return;
  // The NUL goes out too: the stock server sends strlen + 1 bytes and C clients rely on it.
  if (::sendto(r.fd, text, len + 1, 0, reinterpret_cast<const sockaddr*>(&r.client), sizeof r.client) < 0) {
    if (r.socket_errors++ < 5) logLine("robot %d: sendto failed: %s", index, std::strerror(errno));
  }
}
void sendText(int index, Robot& r, const char* text) { sendText(index, r, text, std::strlen(text)); }

enum class Received { Nothing, Datagram, Error };

// Waits up to timeout_s for one datagram; buf receives it NUL-terminated (at most
// kMaxDatagram bytes; `truncated` tells when it was longer).
// Sets the socket's receive timeout (SO_RCVTIMEO) unless the one it has is at most 2 %
// (+0.2 ms) longer: callers ask for "the timeout minus the microseconds already spent",
// which must not cost a syscall every tick.
bool setReceiveTimeout(Robot& r, double timeout_s) {
  if (r.rcvtimeo_s >= timeout_s && r.rcvtimeo_s <= timeout_s * 1.02 + 2e-4) return true;
  timeval tv{};
  tv.tv_sec = static_cast<time_t>(timeout_s);
  tv.tv_usec = static_cast<suseconds_t>((timeout_s - static_cast<double>(tv.tv_sec)) * 1e6);
  if (tv.tv_sec == 0 && tv.tv_usec == 0) tv.tv_usec = 1;  // 0 would mean "block for ever"
  if (::setsockopt(r.fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv) != 0) return false;
  r.rcvtimeo_s = timeout_s;
  return true;
}

Received receive(Robot& r, double timeout_s, char (&buf)[kMaxDatagram + 1], std::size_t& len,
                 sockaddr_in& from, bool& truncated) {
  const auto now0 = Clock::now();
  const auto deadline = now0 + std::chrono::duration<double>(timeout_s);
  // Optionally poll the socket for a few microseconds before sleeping: on an idle machine
  // that saves a sleep and a wake-up per step; on a busy one it only burns CPU (default 0).
  const auto spin_until = now0 + std::chrono::microseconds(g_params.spin_us);
  // Waiting is one blocking recvfrom with SO_RCVTIMEO: every syscall costs (most of the
  // server's time per tick is in the kernel).
  bool block = timeout_s > 0 && g_params.spin_us <= 0;
  double wait_s = timeout_s;
  for (;;) {
    if (block && !setReceiveTimeout(r, wait_s)) return Received::Error;
    socklen_t alen = sizeof from;
    const ssize_t n = ::recvfrom(r.fd, buf, kMaxDatagram, MSG_TRUNC | (block ? 0 : MSG_DONTWAIT),
                                 reinterpret_cast<sockaddr*>(&from), &alen);
    if (n >= 0) {
      truncated = static_cast<std::size_t>(n) > kMaxDatagram;
      len = truncated ? kMaxDatagram : static_cast<std::size_t>(n);
      buf[len] = '\0';
      // Strip the trailing NUL(s) a C client may send with its string.
      while (len > 0 && buf[len - 1] == '\0') --len;
      return Received::Datagram;
    }
    // ECONNREFUSED (an ICMP error from an earlier send) is not fatal.
    if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR && errno != ECONNREFUSED)
      return Received::Error;
    if (block && (errno == EAGAIN || errno == EWOULDBLOCK)) return Received::Nothing;  // timed out
    const auto now = Clock::now();
    if (now >= deadline) return Received::Nothing;
    block = now >= spin_until;
    wait_s = std::chrono::duration<double>(deadline - now).count();
  }
}

bool looksLikeInit(const char* text) {
  return std::strstr(text, "(init") != nullptr || !std::strncmp(text, "SCR", 3);
}

// Handles an identification datagram: adopts the sender as the client, its angles, and
// answers ***identified***.
void identify(int index, Robot& r, const char* text, const sockaddr_in& from) {
  std::string id;
  std::array<double, kTrackSensors> angles{};
  if (rcbc::torcs::parseInit(text, id, angles)) {
    r.angles_deg = angles;
  } else {
    r.angles_deg = rcbc::torcs::defaultTrackSensorAngles();  // stock: bad init -> defaults
  }
  r.client = from;
  r.has_client = true;
  r.last_heard = Clock::now();
  sendText(index, r, "***identified***");
  if (r.timed_fallback) {
    r.timed_fallback = false;
    logLine("robot %d: a client identified: it takes over, back to sync mode (tick %llu)", index,
            static_cast<unsigned long long>(r.tick));
  } else if (g_params.verbose) {
    logLine("robot %d: client identified", index);
  }
}

// Parses one action datagram as the module is set up to (stock-compatible or strict).
// False: the caller applies the safe action. Stock corrections are counted per kind and
// logged the first time each kind occurs, with its value.
bool parseClientAction(int index, Robot& r, const char* buf, std::size_t len, bool truncated,
                       ScrAction& action) {
  rcbc::torcs::ScrParseStatus st;
  if (truncated) {
    st = rcbc::torcs::ScrParseStatus{false, "datagram longer than 1000 bytes", kMaxDatagram};
  } else if (g_params.strict_actions) {
    st = rcbc::torcs::parseAction(std::string_view(buf, len), action);
  } else {
    st = rcbc::torcs::parseActionAsStock(std::string_view(buf, len), action, r.corrections);
    if (st && r.corrections.any()) {
      for (int k = 0; k < rcbc::torcs::kScrActionCorrectionKinds; ++k) {
        if (!r.corrections.seen[k]) continue;
        if (r.corrected[k]++ == 0 || g_params.verbose)
          logLine("robot %d: action %s (%s, tick %llu); stock behaviour, logged once and counted", index,
                  rcbc::torcs::toString(static_cast<ScrActionCorrection>(k)), r.corrections.value[k].c_str(),
                  static_cast<unsigned long long>(r.tick));
      }
    }
  }
  if (st) return true;
  if (r.rejected++ < 10 || g_params.verbose)
    logLine("robot %d: action rejected (%s), braking instead; %llu so far", index, st.message.c_str(),
            static_cast<unsigned long long>(r.rejected));
  return false;
}

// ---------------------------------------------------------------------------------------
// Sensors.

double normPi(double a) {
  while (a > kPi) a -= 2 * kPi;
  while (a < -kPi) a += 2 * kPi;
  return a;
}

// Numbers as the stock server writes them (%.6g), by formatGeneral: formatting is the
// largest part of the module's own time per tick.
void appendNumbers(std::string& out, const char* name, const double* v, int n, int digits = 6) {
  char buf[40];
  out += '(';
  out += name;
  for (int i = 0; i < n; ++i) {
    out += ' ';
    out.append(buf, static_cast<std::size_t>(rcbc::torcs_driver::formatGeneral(v[i], digits, buf)));
  }
  out += ')';
}
void appendInteger(std::string& out, const char* name, long long v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "(%s %lld)", name, v);
  out += buf;
}

void buildState(int index, Robot& r, tCarElt* car, tSituation* s) {
  const double track_pos = 2.0 * car->_trkPos.toMiddle / car->_trkPos.seg->width;
  const double angle = normPi(RtTrackSideTgAngleL(&car->_trkPos) - car->_yaw);
  const bool on_track = track_pos >= -1.0 && track_pos <= 1.0;
  const int cell = on_track ? g_geometry.cellOf(car) : -1;
  const Vec2 p{car->_pos_X, car->_pos_Y};

  // SCR angles are clockwise from the car's axis (positive to the right); TORCS yaw is
  // counter-clockwise, hence yaw - angle.
  double track[kTrackSensors];
  for (int i = 0; i < kTrackSensors; ++i)
    track[i] =
        cell >= 0 ? g_geometry.strip.castRay(p, car->_yaw - r.angles_deg[i] * kPi / 180.0, cell, kSensorRange)
                  : -1.0;
  double focus[kFocusSensors];
  const bool focus_ok = cell >= 0 && std::fabs(r.last.focus_deg) <= 90.0;
  for (int i = 0; i < kFocusSensors; ++i)
    focus[i] = focus_ok ? g_geometry.strip.castRay(p, car->_yaw - (r.last.focus_deg + i - 2) * kPi / 180.0,
                                                   cell, kSensorRange)
                        : -1.0;

  double opponents[kOpponentSensors];
  for (double& o : opponents) o = kSensorRange;
  for (int j = 0; j < s->_ncars; ++j) {
    const tCarElt* o = s->cars[j];
    if (o == car || (o->_state & RM_CAR_STATE_NO_SIMU)) continue;
    const double dx = o->_pos_X - car->_pos_X, dy = o->_pos_Y - car->_pos_Y;
    const double d = std::hypot(dx, dy);
    if (d >= kSensorRange) continue;
    const double cw_deg = -normPi(std::atan2(dy, dx) - car->_yaw) * 180.0 / kPi;  // clockwise
    int sector = static_cast<int>(std::floor((cw_deg + 180.0) / 10.0));
    sector = std::min(std::max(sector, 0), kOpponentSensors - 1);
    opponents[sector] = std::min(opponents[sector], d);
  }

  if (r.prev_dist < 0) r.prev_dist = car->race.distFromStartLine;
  double step = car->race.distFromStartLine - r.prev_dist;
  r.prev_dist = car->race.distFromStartLine;
  if (step > 100) step -= g_geometry.length;   // crossed the line backwards
  if (step < -100) step += g_geometry.length;  // crossed the line forwards
  r.dist_raced += step;

  double wheels[4];
  for (int i = 0; i < 4; ++i) wheels[i] = car->_wheelSpinVel(i);

  rcbc::torcs::ScrState& st = r.state;
  st.angle_rad = angle;
  st.current_lap_time_s = car->_curLapTime;
  st.damage = car->_dammage;
  st.distance_from_start_m = car->race.distFromStartLine;
  st.distance_raced_m = r.dist_raced;
  st.fuel_l = car->_fuel;
  st.gear = car->_gear;
  st.last_lap_time_s = car->_lastLapTime;
  std::copy(std::begin(opponents), std::end(opponents), st.opponents_m.begin());
  st.race_position = car->race.pos;
  // Like the stock server: _enginerpm (rad/s) times 10, which existing clients' gear
  // shifting is tuned to.
  st.engine_rpm = car->_enginerpm * 10.0;
  st.speed_x_mps = car->_speed_x;
  st.speed_y_mps = car->_speed_y;
  st.speed_z_mps = car->_speed_z;
  std::copy(std::begin(track), std::end(track), st.track_edges_m.begin());
  st.track_position = track_pos;
  std::copy(std::begin(wheels), std::end(wheels), st.wheel_spin_rad_s.begin());
  st.z_m = car->_pos_Z - RtTrackHeightL(&car->_trkPos);
  std::copy(std::begin(focus), std::end(focus), st.focus_m.begin());
  st.has_tick = true;
  st.tick = r.tick;
  st.has_pose = true;
  st.pose_x_m = car->_pos_X;
  st.pose_y_m = car->_pos_Y;
  st.pose_yaw_rad = normPi(car->_yaw);
  // The codec's group table gives names, order and units (km/h on the wire); numbers as
  // the stock server writes them (%.6g), the pose with 9 digits.
  std::string& out = r.out;
  out.clear();
  rcbc::torcs::forEachScrGroup(st, [&](const rcbc::torcs::ScrStateGroup& g, const double* values, int count) {
    if (g.kind == rcbc::torcs::ScrGroupKind::Integer || g.kind == rcbc::torcs::ScrGroupKind::Tick)
      appendInteger(out, g.name.data(), static_cast<long long>(values[0]));
    else
      appendNumbers(out, g.name.data(), values, count, g.kind == rcbc::torcs::ScrGroupKind::Pose ? 9 : 6);
  });
  if (out.size() > kMaxDatagram - 1) {
    // Cannot happen with %.6g numbers (about 700 bytes); never send a datagram a stock
    // client could not hold.
    logLine("robot %d: state of %zu bytes exceeds %zu, truncated", index, out.size(), kMaxDatagram - 1);
    out.resize(kMaxDatagram - 1);
  }
}

void applyAction(tCarElt* car, const ScrAction& a) {
  car->_steerCmd = static_cast<tdble>(a.steering);
  car->_accelCmd = static_cast<tdble>(a.throttle);
  car->_brakeCmd = static_cast<tdble>(a.brake);
  car->_clutchCmd = static_cast<tdble>(a.clutch);
  car->_gearCmd = a.gear;
}

// The race engine's global state, to steer what follows a race end (restart or quit).
tRmInfo* raceEngine() {
  void* sym = ::dlsym(RTLD_DEFAULT, "ReInfo");
  return sym ? *static_cast<tRmInfo**>(sym) : nullptr;
}

// ---------------------------------------------------------------------------------------
// Robot interface.

void initTrack(int index, tTrack* track, void* /*carHandle*/, void** carParmHandle, tSituation* /*s*/) {
  *carParmHandle = nullptr;     // the car's default setup
  g_restart_requested = false;  // a new race begins
  g_end_requested = false;
  if (g_track != track) {
    g_track = track;
    g_geometry.build(track);
  }
  // The engine calls rbNewTrack for every car before the first rbNewRace: opening the
  // socket here lets every client's init wait in its socket while earlier cars' newRace
  // still waits for theirs. After a restart the socket is still open (rbShutdown keeps
  // it), so a client's immediate re-identification is not lost between two races.
  Robot& r = g_robots[index];
  const Params previous = g_params;
  g_params = loadParams();
  const bool keep =
      r.fd >= 0 && previous.base_port == g_params.base_port && previous.bind_address == g_params.bind_address;
  const int fd = keep ? r.fd : -1;
  if (!keep) closeSocket(r);
  r = Robot{};
  r.fd = fd;
  if (r.fd < 0) openSocket(index, r);  // on failure the car brakes for the whole race
}

void newRace(int index, tCarElt* /*car*/, tSituation* /*s*/) {
  Robot& r = g_robots[index];
  if (r.fd < 0) return;
  logLine("robot %d: waiting for an SCR client on UDP port %d (%s mode)", index, g_params.base_port + index,
          g_params.synchronous ? "sync" : "timed");
  // Like the stock server, the race does not start before the client has identified.
  char buf[kMaxDatagram + 1];
  std::size_t len = 0;
  sockaddr_in from{};
  bool truncated = false;
  for (;;) {
    const Received got = receive(r, 3600.0, buf, len, from, truncated);
    if (got == Received::Error) {
      logLine("robot %d: receive failed while waiting for a client: %s", index, std::strerror(errno));
      closeSocket(r);
      return;
    }
    if (got == Received::Datagram && !truncated && looksLikeInit(buf)) {
      identify(index, r, buf, from);
      break;
    }
  }
  // A client that retried its init while waiting has more copies queued: they are part of
  // this handshake, not new ones, so they get no second ***identified***.
  while (receive(r, 0.0, buf, len, from, truncated) == Received::Datagram) {
  }
}

// Ends the race for every car: the client is gone (or cannot be served).
void endRaceNow(tSituation* s) {
  g_end_requested = true;
  s->_raceState = RM_RACE_ENDED;
}

void drive(int index, tCarElt* car, tSituation* s) {
  Robot& r = g_robots[index];
  ++r.tick;
  if (g_restart_requested || g_end_requested || r.fd < 0 || !r.has_client) {
    // Before the start signal the engine resets the race state at every step: say it again.
    if (g_restart_requested || g_end_requested) s->_raceState = RM_RACE_ENDED;
    applyAction(car, safeAction(r.last));
    return;
  }
  buildState(index, r, car, s);

  char buf[kMaxDatagram + 1];
  std::size_t len = 0;
  sockaddr_in from{};
  bool truncated = false;
  // Sync mode, unless the client stopped answering: then the stock timed semantics.
  const bool synchronous = g_params.synchronous && !r.timed_fallback;
  // Datagrams already waiting answer earlier states (late actions) or are repeated
  // handshakes: take them before sending this tick's state, so that a late action is never
  // mistaken for the answer to this one (the stock server's lag that never recovers).
  while (receive(r, 0.0, buf, len, from, truncated) == Received::Datagram) {
    r.last_heard = Clock::now();
    if (!truncated && looksLikeInit(buf)) {
      identify(index, r, buf, from);
    } else if (!synchronous) {
      ScrAction a;
      if (parseClientAction(index, r, buf, len, truncated, a)) r.last = a;  // a bad one is dropped
    }
  }

  sendText(index, r, r.out.c_str(), r.out.size());
  ScrAction action = r.last;
  bool got_action = false;
  auto start = Clock::now();
  for (;;) {
    // The mode may change while waiting (a client identifying again): wait as it says now.
    const double timeout =
        g_params.synchronous && !r.timed_fallback ? g_params.client_timeout_s : g_params.timed_timeout_s;
    const double left = timeout - std::chrono::duration<double>(Clock::now() - start).count();
    const Received got = receive(r, std::max(left, 0.0), buf, len, from, truncated);
    if (got == Received::Nothing) break;
    if (got == Received::Error) {
      if (r.socket_errors++ < 5) logLine("robot %d: receive failed: %s", index, std::strerror(errno));
      break;
    }
    r.last_heard = Clock::now();
    if (!truncated && looksLikeInit(buf)) {
      // A client (re)connecting mid-race: answer and give it the current state.
      identify(index, r, buf, from);
      sendText(index, r, r.out.c_str(), r.out.size());
      start = Clock::now();  // the state went out again: its wait starts now
      continue;
    }
    ScrAction a;
    action = parseClientAction(index, r, buf, len, truncated, a) ? a : safeAction(r.last);
    got_action = true;
    break;
  }
  if (!got_action) {
    ++r.timeouts;
    if (g_params.synchronous && !r.timed_fallback) {
      // The client is stuck or gone: carry on as the stock server does (10 ms a tick, the
      // last action reused) until it identifies again.
      r.timed_fallback = true;
      logLine(
          "robot %d: no action within %.3f s (tick %llu): continuing in timed mode (%.0f ms a tick, "
          "the last action reused) until the client identifies again",
          index, g_params.client_timeout_s, static_cast<unsigned long long>(r.tick),
          g_params.timed_timeout_s * 1e3);
    } else if (g_params.verbose) {
      logLine("robot %d: no action within %.3f s (tick %llu)", index, g_params.timed_timeout_s,
              static_cast<unsigned long long>(r.tick));
    }
    // A client that stays silent is gone: rather than drive on for ever (holding the port),
    // end the race, so torcs-bin exits and frees it.
    const double silent_s = std::chrono::duration<double>(Clock::now() - r.last_heard).count();
    if (g_params.client_gone_s > 0 && silent_s >= g_params.client_gone_s) {
      logLine("robot %d: nothing from the client for %.1f s (tick %llu): it is gone, ending the race", index,
              silent_s, static_cast<unsigned long long>(r.tick));
      endRaceNow(s);
    }
  }
  r.last = action;
  applyAction(car, action);
  if (action.meta == 1) {
    // Ending the race makes the race engine clean up (rbShutdown sends ***restart***) and
    // run the next race of the event, which rbShutdown arranges to be the same race.
    g_restart_requested = true;
    s->_raceState = RM_RACE_ENDED;
  }
}

void endRace(int /*index*/, tCarElt* /*car*/, tSituation* /*s*/) {}

void shutdownRobot(int index) {
  Robot& r = g_robots[index];
  tRmInfo* re = raceEngine();
  const int races = re && re->params ? GfParmGetEltNb(re->params, RM_SECT_RACES) : 0;
  const bool restart = g_restart_requested && !g_end_requested && re && re->results && races >= 2;
  if (re && re->results && races >= 1) {
    // The race XML lists the race twice: setting "current race" to the one before the
    // last makes the engine run it again; setting it to the last ends the event.
    GfParmSetNum(re->results, RE_SECT_CURRENT, RE_ATTR_CUR_RACE, nullptr,
                 static_cast<tdble>(restart ? races - 1 : races));
  }
  sendText(index, r, restart ? "***restart***" : "***shutdown***");
  const bool keep_socket = restart;
  if (r.rejected || r.timeouts || r.socket_errors)
    logLine("robot %d: %llu ticks, %llu actions rejected, %llu timeouts, %llu socket errors", index,
            static_cast<unsigned long long>(r.tick), static_cast<unsigned long long>(r.rejected),
            static_cast<unsigned long long>(r.timeouts), static_cast<unsigned long long>(r.socket_errors));
  for (int k = 0; k < rcbc::torcs::kScrActionCorrectionKinds; ++k)
    if (r.corrected[k])
      logLine("robot %d: %llu actions with %s", index, static_cast<unsigned long long>(r.corrected[k]),
              rcbc::torcs::toString(static_cast<ScrActionCorrection>(k)));
  if (!keep_socket) closeSocket(r);
}

int pitCmd(int /*index*/, tCarElt* /*car*/, tSituation* /*s*/) { return ROB_PIT_IM; }

int initFuncPt(int index, void* pt) {
  auto* itf = static_cast<tRobotItf*>(pt);
  itf->rbNewTrack = initTrack;
  itf->rbNewRace = newRace;
  itf->rbDrive = drive;
  itf->rbPitCmd = pitCmd;
  itf->rbEndRace = endRace;
  itf->rbShutdown = shutdownRobot;
  itf->index = index;
  return 0;
}

}  // namespace

// Module entry point: TORCS calls the function named like the module.
extern "C" __attribute__((visibility("default"))) int rcbc_scr(tModInfo* modInfo) {
  // The race engine unloads robot modules after every race; stay loaded, so the sockets
  // kept open across a restart stay valid (and owned).
  Dl_info self{};
  if (::dladdr(reinterpret_cast<void*>(&initFuncPt), &self) && self.dli_fname)
    ::dlopen(self.dli_fname, RTLD_NOW | RTLD_NOLOAD | RTLD_NODELETE);
  std::memset(modInfo, 0, kMaxRobots * sizeof(tModInfo));
  for (int i = 0; i < kMaxRobots; ++i) {
    modInfo[i].name = strdup(kRobotNames[i]);
    modInfo[i].desc = strdup("rcbc SCR server robot");
    modInfo[i].fctInit = initFuncPt;
    modInfo[i].gfId = ROB_IDENT;
    modInfo[i].index = i;
  }
  return 0;
}
