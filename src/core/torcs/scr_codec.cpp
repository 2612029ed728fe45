#include "rcbc/torcs/scr_codec.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>

namespace rcbc::torcs {

namespace {
using K = ScrGroupKind;
template <std::size_t N>
double* first(std::array<double, N>& a) {
  return a.data();
}
}  // namespace

// Wire order: the stock SCR server's (focus last), then (tick) and (pose).
const ScrStateGroup kScrStateGroups[] = {
    {"angle", K::Reals, 1, true, 1.0, 1.0, [](ScrState& s) { return &s.angle_rad; }, nullptr},
    {"curLapTime", K::Reals, 1, true, 1.0, 1.0, [](ScrState& s) { return &s.current_lap_time_s; }, nullptr},
    {"damage", K::Reals, 1, true, 1.0, 1.0, [](ScrState& s) { return &s.damage; }, nullptr},
    {"distFromStart", K::Reals, 1, true, 1.0, 1.0, [](ScrState& s) { return &s.distance_from_start_m; },
     nullptr},
    {"distRaced", K::Reals, 1, true, 1.0, 1.0, [](ScrState& s) { return &s.distance_raced_m; }, nullptr},
    {"fuel", K::Reals, 1, true, 1.0, 1.0, [](ScrState& s) { return &s.fuel_l; }, nullptr},
    {"gear", K::Integer, 1, true, 1.0, 1.0, nullptr, [](ScrState& s) { return &s.gear; }},
    {"lastLapTime", K::Reals, 1, true, 1.0, 1.0, [](ScrState& s) { return &s.last_lap_time_s; }, nullptr},
    {"opponents", K::Reals, kScrOpponentSensors, true, 1.0, 1.0,
     [](ScrState& s) { return first(s.opponents_m); }, nullptr},
    {"racePos", K::Integer, 1, true, 1.0, 1.0, nullptr, [](ScrState& s) { return &s.race_position; }},
    {"rpm", K::Reals, 1, true, 1.0, 1.0, [](ScrState& s) { return &s.engine_rpm; }, nullptr},
    {"speedX", K::Reals, 1, true, 3.6, kKmhToMps, [](ScrState& s) { return &s.speed_x_mps; }, nullptr},
    {"speedY", K::Reals, 1, true, 3.6, kKmhToMps, [](ScrState& s) { return &s.speed_y_mps; }, nullptr},
    {"speedZ", K::Reals, 1, true, 3.6, kKmhToMps, [](ScrState& s) { return &s.speed_z_mps; }, nullptr},
    {"track", K::Reals, kScrTrackSensors, true, 1.0, 1.0, [](ScrState& s) { return first(s.track_edges_m); },
     nullptr},
    {"trackPos", K::Reals, 1, true, 1.0, 1.0, [](ScrState& s) { return &s.track_position; }, nullptr},
    {"wheelSpinVel", K::Reals, kScrWheels, true, 1.0, 1.0,
     [](ScrState& s) { return first(s.wheel_spin_rad_s); }, nullptr},
    {"z", K::Reals, 1, true, 1.0, 1.0, [](ScrState& s) { return &s.z_m; }, nullptr},
    {"focus", K::Reals, kScrFocusSensors, true, 1.0, 1.0, [](ScrState& s) { return first(s.focus_m); },
     nullptr},
    {"tick", K::Tick, 1, false, 1.0, 1.0, nullptr, nullptr},
    {"pose", K::Pose, 3, false, 1.0, 1.0, nullptr, nullptr},
};
const int kScrStateGroupCount = static_cast<int>(sizeof kScrStateGroups / sizeof kScrStateGroups[0]);

namespace {

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

// Drops trailing whitespace and NUL bytes (the stock server sends strlen+1 bytes). A NUL
// anywhere else is not whitespace: it makes the token it sits in malformed.
std::string_view trimTrailing(std::string_view s) {
  while (!s.empty() && (isSpace(s.back()) || s.back() == '\0')) s.remove_suffix(1);
  return s;
}

ScrParseStatus failure(std::string message, std::size_t offset) {
  ScrParseStatus st;
  st.ok = false;
  st.message = std::move(message) + " (at byte " + std::to_string(offset) + ")";
  st.offset = offset;
  return st;
}

std::string quoted(std::string_view s) {
  constexpr std::size_t kMax = 40;  // keep messages readable on garbage input
  std::string out = "'";
  for (char c : s.substr(0, kMax)) out += (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) ? '?' : c;
  if (s.size() > kMax) out += "...";
  return out + "'";
}

// Whitespace-separated tokens of one group body (between the name and ')').
class Tokens {
 public:
  Tokens(std::string_view body, std::size_t base) : body_(body), base_(base) {}
  bool next(std::string_view& token, std::size_t& offset) {
    while (pos_ < body_.size() && isSpace(body_[pos_])) ++pos_;
    if (pos_ >= body_.size()) return false;
    std::size_t start = pos_;
    while (pos_ < body_.size() && !isSpace(body_[pos_])) ++pos_;
    token = body_.substr(start, pos_ - start);
    offset = base_ + start;
    return true;
  }

 private:
  std::string_view body_;
  std::size_t base_;
  std::size_t pos_ = 0;
};

// Strict decimal number: the whole token, finite. A leading '+' is accepted.
bool parseDouble(std::string_view tok, double& value) {
  if (tok.size() > 1 && tok[0] == '+' && tok[1] != '-' && tok[1] != '+') tok.remove_prefix(1);
  const char* end = tok.data() + tok.size();
  auto [ptr, ec] = std::from_chars(tok.data(), end, value, std::chars_format::general);
  return ec == std::errc() && ptr == end && std::isfinite(value);
}

bool parseUnsigned(std::string_view tok, std::uint64_t& value) {
  const char* end = tok.data() + tok.size();
  auto [ptr, ec] = std::from_chars(tok.data(), end, value, 10);
  return ec == std::errc() && ptr == end;
}

// Integral value written as an integer or as a float with a zero fraction ("1" or "1.0").
bool parseIntegral(std::string_view tok, int& value) {
  double d = 0.0;
  if (!parseDouble(tok, d) || d != std::floor(d) || d < std::numeric_limits<int>::min() ||
      d > std::numeric_limits<int>::max())
    return false;
  value = static_cast<int>(d);
  return true;
}

// Walks "(name v v v)(name v)..." calling on_group(name, name_offset, tokens) for each group;
// on_group returns a failed status to stop.
template <typename OnGroup>
ScrParseStatus scanGroups(std::string_view text, OnGroup&& on_group, std::size_t start = 0) {
  text = trimTrailing(text);
  std::size_t i = start;
  bool any = false;
  while (true) {
    while (i < text.size() && isSpace(text[i])) ++i;
    if (i >= text.size()) break;
    if (text[i] == ')') return failure("unbalanced parentheses: ')' outside a group", i);
    if (text[i] != '(')
      return failure("unexpected text " + quoted(text.substr(i, 16)) + " outside a group", i);
    const std::size_t open = i++;
    std::size_t close = i;
    while (close < text.size() && text[close] != ')' && text[close] != '(') ++close;
    if (close >= text.size())
      return failure("unbalanced parentheses: group opened here is never closed", open);
    if (text[close] == '(')
      return failure("unbalanced parentheses: '(' inside a group opened at byte " + std::to_string(open),
                     close);
    std::size_t name_start = i;
    while (name_start < close && isSpace(text[name_start])) ++name_start;
    std::size_t name_end = name_start;
    while (name_end < close && !isSpace(text[name_end])) ++name_end;
    if (name_end == name_start) return failure("group without a name", open);
    std::string_view name = text.substr(name_start, name_end - name_start);
    Tokens tokens(text.substr(name_end, close - name_end), name_end);
    ScrParseStatus st = on_group(name, name_start, tokens);
    if (!st) return st;
    any = true;
    i = close + 1;
  }
  if (!any) return failure("no group found (empty message)", 0);
  return {};
}

// Reads exactly `count` numbers of a known group into out[0..count).
ScrParseStatus readNumbers(std::string_view name, std::size_t name_offset, Tokens& tokens, double* out,
                           int count) {
  std::string_view tok;
  std::size_t off = name_offset;
  int n = 0;
  while (tokens.next(tok, off)) {
    if (n == count)
      return failure("group '" + std::string(name) + "' has more than " + std::to_string(count) + " value(s)",
                     off);
    if (!parseDouble(tok, out[n]))
      return failure("group '" + std::string(name) + "' value " + std::to_string(n + 1) + " " + quoted(tok) +
                         " is not a finite number",
                     off);
    ++n;
  }
  if (n != count)
    return failure("group '" + std::string(name) + "' has " + std::to_string(n) + " value(s), expected " +
                       std::to_string(count),
                   name_offset);
  return {};
}

ScrParseStatus readIntegral(std::string_view name, std::size_t name_offset, Tokens& tokens, int& out) {
  std::string_view tok;
  std::size_t off = name_offset;
  if (!tokens.next(tok, off))
    return failure("group '" + std::string(name) + "' has 0 values, expected 1", name_offset);
  if (!parseIntegral(tok, out))
    return failure("group '" + std::string(name) + "' value " + quoted(tok) + " is not an integer", off);
  std::string_view extra;
  if (tokens.next(extra, off))
    return failure("group '" + std::string(name) + "' has more than 1 value(s)", off);
  return {};
}

int findGroup(std::string_view name) {
  for (int g = 0; g < kScrStateGroupCount; ++g)
    if (kScrStateGroups[g].name == name) return g;
  return -1;
}

void appendNumber(std::string& out, double v) {
  char buf[64];
  auto [ptr, ec] = std::to_chars(buf, buf + sizeof(buf), v);
  (void)ec;  // 64 bytes always hold a shortest double
  out.append(buf, ptr);
}

void appendInt(std::string& out, long long v) {
  char buf[32];
  auto [ptr, ec] = std::to_chars(buf, buf + sizeof(buf), v);
  (void)ec;
  out.append(buf, ptr);
}

void appendGroup(std::string& out, const char* name, const double* values, int count, double scale = 1.0) {
  out += '(';
  out += name;
  for (int k = 0; k < count; ++k) {
    out += ' ';
    appendNumber(out, values[k] * scale);
  }
  out += ')';
}

void appendGroup(std::string& out, const char* name, double value, double scale = 1.0) {
  appendGroup(out, name, &value, 1, scale);
}

void appendIntGroup(std::string& out, const char* name, long long value) {
  out += '(';
  out += name;
  out += ' ';
  appendInt(out, value);
  out += ')';
}

void checkRange(const char* field, double v, double lo, double hi) {
  if (!std::isfinite(v) || v < lo || v > hi)
    throw std::invalid_argument("SCR action: " + std::string(field) + " = " + std::to_string(v) +
                                " is not a finite value in [" + std::to_string(lo) + ", " +
                                std::to_string(hi) + "]; clamp it before formatting");
}

}  // namespace

ScrParseStatus parseState(std::string_view text, ScrState& s) {
  s.has_tick = false;
  s.has_pose = false;
  s.unknown_groups.clear();
  bool seen[32] = {};
  static_assert(sizeof seen >= sizeof kScrStateGroups / sizeof kScrStateGroups[0]);
  double buf[kScrOpponentSensors];

  ScrParseStatus st = scanGroups(text, [&](std::string_view name, std::size_t off, Tokens& tokens) {
    const int k = findGroup(name);
    if (k < 0) {
      auto& group = s.unknown_groups.emplace_back(std::string(name), std::vector<std::string>{});
      std::string_view tok;
      std::size_t tok_off = 0;
      while (tokens.next(tok, tok_off)) group.second.emplace_back(tok);
      return ScrParseStatus{};
    }
    if (seen[k]) return failure("duplicate group '" + std::string(name) + "'", off);
    seen[k] = true;
    const ScrStateGroup& g = kScrStateGroups[k];
    ScrParseStatus r;
    switch (g.kind) {
      case ScrGroupKind::Reals: {
        double* dst = g.reals(s);
        r = readNumbers(name, off, tokens, dst, g.count);
        if (r && g.si_per_wire != 1.0)
          for (int i = 0; i < g.count; ++i) dst[i] *= g.si_per_wire;
        break;
      }
      case ScrGroupKind::Integer:
        r = readIntegral(name, off, tokens, *g.integer(s));
        break;
      case ScrGroupKind::Tick: {
        std::string_view tok;
        std::size_t tok_off = off;
        if (!tokens.next(tok, tok_off)) return failure("group 'tick' has 0 values, expected 1", off);
        if (!parseUnsigned(tok, s.tick))
          return failure("group 'tick' value " + quoted(tok) + " is not a non-negative integer", tok_off);
        if (tokens.next(tok, tok_off)) return failure("group 'tick' has more than 1 value(s)", tok_off);
        s.has_tick = true;
        break;
      }
      case ScrGroupKind::Pose:
        r = readNumbers(name, off, tokens, buf, 3);
        if (r) {
          s.pose_x_m = buf[0];
          s.pose_y_m = buf[1];
          s.pose_yaw_rad = buf[2];
          s.has_pose = true;
        }
        break;
    }
    return r;
  });
  if (!st) return st;
  for (int k = 0; k < kScrStateGroupCount; ++k)
    if (kScrStateGroups[k].mandatory && !seen[k])
      return failure("mandatory group '" + std::string(kScrStateGroups[k].name) + "' is missing",
                     text.size());
  return {};
}

ScrState parseStateOrThrow(std::string_view text) {
  ScrState s;
  ScrParseStatus st = parseState(text, s);
  if (!st) throw ScrParseError("SCR state: " + st.message);
  return s;
}

void formatState(const ScrState& s, std::string& out) {
  out.clear();
  forEachScrGroup(s, [&](const ScrStateGroup& g, const double* values, int count) {
    if (g.kind == ScrGroupKind::Integer) {
      appendIntGroup(out, g.name.data(), static_cast<long long>(values[0]));
    } else if (g.kind == ScrGroupKind::Tick) {
      out += "(tick ";
      char buf[32];
      auto [ptr, ec] = std::to_chars(buf, buf + sizeof(buf), s.tick);  // exact beyond 2^53 too
      (void)ec;
      out.append(buf, ptr);
      out += ')';
    } else {
      appendGroup(out, g.name.data(), values, count);
    }
  });
  for (const auto& [name, values] : s.unknown_groups) {
    out += '(';
    out += name;
    for (const auto& v : values) {
      out += ' ';
      out += v;
    }
    out += ')';
  }
}

std::string formatState(const ScrState& state) {
  std::string out;
  formatState(state, out);
  return out;
}

void formatAction(const ScrAction& a, std::string& out) {
  checkRange("steering", a.steering, -1.0, 1.0);
  checkRange("throttle", a.throttle, 0.0, 1.0);
  checkRange("brake", a.brake, 0.0, 1.0);
  checkRange("clutch", a.clutch, 0.0, 1.0);
  checkRange("gear", a.gear, -1, 6);
  checkRange("focus", a.focus_deg, -90.0, 90.0);
  if (a.meta != 0 && a.meta != 1)
    throw std::invalid_argument("SCR action: meta = " + std::to_string(a.meta) + " must be 0 or 1");
  out.clear();
  appendGroup(out, "accel", a.throttle);
  appendGroup(out, "brake", a.brake);
  appendGroup(out, "clutch", a.clutch);
  appendIntGroup(out, "gear", a.gear);
  appendGroup(out, "steer", a.steering);
  appendGroup(out, "focus", a.focus_deg);
  appendIntGroup(out, "meta", a.meta);
}

std::string formatAction(const ScrAction& action) {
  std::string out;
  formatAction(action, out);
  return out;
}

namespace {

struct ActionKey {
  std::string_view name;
  double lo, hi;
  ScrActionCorrection correction;  // when a stock-compatible parse corrects it
};
constexpr int kActionKeys = 7;
constexpr ActionKey kActionKeyTable[kActionKeys] = {{"accel", 0, 1, ScrActionCorrection::AccelClamped},
                                                    {"brake", 0, 1, ScrActionCorrection::BrakeClamped},
                                                    {"clutch", 0, 1, ScrActionCorrection::ClutchClamped},
                                                    {"gear", -1, 6, ScrActionCorrection::GearClamped},
                                                    {"steer", -1, 1, ScrActionCorrection::SteerClamped},
                                                    {"focus", -90, 90, ScrActionCorrection::FocusIgnored},
                                                    {"meta", 0, 1, ScrActionCorrection::MetaIgnored}};

void setActionField(ScrAction& a, int key, double v) {
  switch (key) {
    case 0:
      a.throttle = v;
      break;
    case 1:
      a.brake = v;
      break;
    case 2:
      a.clutch = v;
      break;
    case 3:
      a.gear = static_cast<int>(v);
      break;
    case 4:
      a.steering = v;
      break;
    case 5:
      a.focus_deg = v;
      break;
    case 6:
      a.meta = static_cast<int>(v);
      break;
  }
}

void note(ScrActionCorrections* c, ScrActionCorrection kind, std::string_view value) {
  const int k = static_cast<int>(kind);
  if (c->seen[k]) return;
  c->seen[k] = true;
  c->value[k].assign(value);
}

// The one action parser: strict when `corrections` is null, else as the stock server.
ScrParseStatus parseActionImpl(std::string_view text, ScrAction& a, ScrActionCorrections* corrections) {
  a = ScrAction{};
  if (corrections) *corrections = ScrActionCorrections{};
  const bool strict = corrections == nullptr;
  unsigned seen_keys = 0;  // bit k: kActionKeyTable[k] already read
  return scanGroups(text, [&](std::string_view name, std::size_t off, Tokens& tokens) {
    int k = 0;
    while (k < kActionKeys && kActionKeyTable[k].name != name) ++k;
    if (k == kActionKeys) {
      if (strict) return failure("unknown action key '" + std::string(name) + "'", off);
      note(corrections, ScrActionCorrection::UnknownKey, name);  // stock: ignored, whatever it holds
      return ScrParseStatus{};
    }
    double v[kScrFocusSensors];
    std::string_view tok, first_tok;
    std::size_t tok_off = off;
    int n = 0;
    const int most = k == 5 ? kScrFocusSensors : 1;  // snakeoil sends all five focus directions
    while (tokens.next(tok, tok_off)) {
      if (n == most)
        return failure(
            "action key '" + std::string(name) + "' has more than " + std::to_string(most) + " value(s)",
            tok_off);
      if (!parseDouble(tok, v[n]))
        return failure("action '" + std::string(name) + "' value " + quoted(tok) + " is not a finite number",
                       tok_off);
      if (n == 0) first_tok = tok;
      ++n;
    }
    if (n == 0) return failure("action key '" + std::string(name) + "' has no value", off);
    if (seen_keys & (1u << k)) {
      if (strict) return failure("duplicate action key '" + std::string(name) + "'", off);
      note(corrections, ScrActionCorrection::DuplicateKey, name);
      return ScrParseStatus{};
    }
    seen_keys |= 1u << k;
    const ActionKey& key = kActionKeyTable[k];
    const bool integral = k == 3 || k == 6;
    const bool in_range = v[0] >= key.lo && v[0] <= key.hi && (!integral || v[0] == std::floor(v[0]));
    if (!in_range) {
      if (strict) {
        if (v[0] < key.lo || v[0] > key.hi)
          return failure("action '" + std::string(name) + "' value " + std::to_string(v[0]) +
                             " is outside [" + std::to_string(key.lo) + ", " + std::to_string(key.hi) + "]",
                         off);
        return failure(
            "action '" + std::string(name) + "' value " + std::to_string(v[0]) + " is not an integer", off);
      }
      note(corrections, key.correction, first_tok);
      if (k == 5) {
        // Kept as sent: out of range means "no focus reading" to the server.
      } else if (k == 6) {
        v[0] = 0.0;
      } else {
        v[0] = std::clamp(integral ? std::trunc(v[0]) : v[0], key.lo, key.hi);
      }
    }
    setActionField(a, k, v[0]);
    return ScrParseStatus{};
  });
}

}  // namespace

ScrParseStatus parseAction(std::string_view text, ScrAction& a) { return parseActionImpl(text, a, nullptr); }

ScrParseStatus parseActionAsStock(std::string_view text, ScrAction& a, ScrActionCorrections& corrections) {
  return parseActionImpl(text, a, &corrections);
}

bool ScrActionCorrections::any() const {
  for (bool b : seen)
    if (b) return true;
  return false;
}

const char* toString(ScrActionCorrection kind) {
  switch (kind) {
    case ScrActionCorrection::AccelClamped:
      return "accel outside [0, 1]: clamped";
    case ScrActionCorrection::BrakeClamped:
      return "brake outside [0, 1]: clamped";
    case ScrActionCorrection::ClutchClamped:
      return "clutch outside [0, 1]: clamped";
    case ScrActionCorrection::SteerClamped:
      return "steer outside [-1, 1]: clamped";
    case ScrActionCorrection::GearClamped:
      return "gear not an integer in [-1, 6]: clamped";
    case ScrActionCorrection::FocusIgnored:
      return "focus outside [-90, 90]: no focus reading";
    case ScrActionCorrection::MetaIgnored:
      return "meta neither 0 nor 1: taken as 0";
    case ScrActionCorrection::UnknownKey:
      return "unknown key: ignored";
    case ScrActionCorrection::DuplicateKey:
      return "duplicate key: the first value counts";
  }
  return "?";
}

std::array<double, kScrTrackSensors> defaultTrackSensorAngles() {
  std::array<double, kScrTrackSensors> a{};
  for (int i = 0; i < kScrTrackSensors; ++i) a[i] = -90.0 + 10.0 * i;
  return a;
}

std::string formatInit(const std::array<double, kScrTrackSensors>& angles_deg, std::string_view client_id) {
  if (client_id.empty() || client_id.find_first_of("() \t\r\n") != std::string_view::npos)
    throw std::invalid_argument("SCR init: client id " + quoted(client_id) +
                                " must be non-empty without spaces or parentheses");
  std::string out(client_id);
  out += "(init";
  for (int i = 0; i < kScrTrackSensors; ++i) {
    if (!std::isfinite(angles_deg[i]) || std::fabs(angles_deg[i]) > 180.0)
      throw std::invalid_argument("SCR init: range-finder angle " + std::to_string(i) + " = " +
                                  std::to_string(angles_deg[i]) +
                                  " is not a finite value in [-180, 180] degrees");
    out += ' ';
    appendNumber(out, angles_deg[i]);
  }
  out += ')';
  return out;
}

ScrParseStatus parseInit(std::string_view text, std::string& client_id,
                         std::array<double, kScrTrackSensors>& angles_deg) {
  const std::size_t open = text.find('(');
  if (open == std::string_view::npos || open == 0)
    return failure("init message must look like '<id>(init a1 ... a19)'", 0);
  client_id.assign(text.substr(0, open));
  if (client_id.find_first_of(") \t\r\n") != std::string::npos)
    return failure("init client id " + quoted(client_id) + " contains spaces or parentheses", 0);
  bool got = false;
  return scanGroups(
      text,
      [&](std::string_view name, std::size_t off, Tokens& tokens) {
        if (name != "init" || got) return failure("expected a single 'init' group", off);
        got = true;
        ScrParseStatus r = readNumbers(name, off, tokens, angles_deg.data(), kScrTrackSensors);
        for (int i = 0; r && i < kScrTrackSensors; ++i)
          if (std::fabs(angles_deg[i]) > 180.0)
            return failure("init angle " + std::to_string(i + 1) + " is outside [-180, 180] degrees", off);
        return r;
      },
      open);
}

ScrMessageKind classifyMessage(std::string_view text) {
  text = trimTrailing(text);
  if (text == "***identified***") return ScrMessageKind::Identified;
  if (text == "***restart***") return ScrMessageKind::Restart;
  if (text == "***shutdown***") return ScrMessageKind::Shutdown;
  std::size_t i = 0;
  while (i < text.size() && isSpace(text[i])) ++i;
  if (i < text.size() && text[i] == '(') return ScrMessageKind::State;
  return ScrMessageKind::Unknown;
}

const char* toString(ScrMessageKind kind) {
  switch (kind) {
    case ScrMessageKind::Identified:
      return "identified";
    case ScrMessageKind::Restart:
      return "restart";
    case ScrMessageKind::Shutdown:
      return "shutdown";
    case ScrMessageKind::State:
      return "state";
    case ScrMessageKind::Unknown:
      return "unknown";
  }
  return "unknown";
}

}  // namespace rcbc::torcs
