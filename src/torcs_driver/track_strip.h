// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
// The racing surface of a closed circuit as a strip of convex cells, and SCR's range
// finders as rays cast through it. Independent of the TORCS headers (the module fills it
// from tTrack, the unit tests from synthetic tracks), header-only so both can use it.
//
// Cross-section i joins left(i) and right(i); cell i lies between cross-sections i and
// i+1 (the last cell wraps to cross-section 0). A ray is walked cell by cell: inside a
// cell it leaves through the left border, the right border (a hit: the distance to the
// track edge), or the cell's start or end line (it continues in the neighbouring cell).
// This is exact for the polygonal strip and costs a few line intersections per cell
// crossed, so 19 rays per game tick stay in the microseconds.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace rcbc::torcs_driver {

struct Vec2 {
  double x = 0.0, y = 0.0;
};

inline Vec2 operator-(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
inline Vec2 operator+(Vec2 a, Vec2 b) { return {a.x + b.x, a.y + b.y}; }
inline Vec2 operator*(double s, Vec2 a) { return {s * a.x, s * a.y}; }
inline double cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }

class TrackStrip {
 public:
  void clear() {
    left_.clear();
    right_.clear();
  }
  // Cross-sections in driving order; the strip closes from the last one back to the first.
  void addCrossSection(Vec2 left, Vec2 right) {
    left_.push_back(left);
    right_.push_back(right);
  }
  int cellCount() const { return static_cast<int>(left_.size()); }
  Vec2 left(int i) const { return left_[wrap(i)]; }
  Vec2 right(int i) const { return right_[wrap(i)]; }

  // True when p lies in cell i (borders included, with a small tolerance).
  bool contains(int i, Vec2 p, double tol = 1e-6) const {
    const Vec2 l0 = left(i), r0 = right(i), l1 = left(i + 1), r1 = right(i + 1);
    // Driving direction is from cross-section i to i+1; left is counter-clockwise.
    return cross(l1 - l0, p - l0) <= tolArea(l1 - l0, tol) &&   // right of the left border
           cross(r1 - r0, p - r0) >= -tolArea(r1 - r0, tol) &&  // left of the right border
           cross(l0 - r0, p - r0) <= tolArea(l0 - r0, tol) &&   // after the start line
           cross(l1 - r1, p - r1) >= -tolArea(l1 - r1, tol);    // before the end line
  }

  // The cell holding p, searched from `hint` outwards over `radius` cells each way;
  // -1 when p is in none of them (off the racing surface).
  int locate(Vec2 p, int hint, int radius = 8) const {
    if (left_.empty()) return -1;
    for (int k = 0; k <= radius; ++k) {
      if (contains(hint + k, p)) return wrap(hint + k);
      if (k > 0 && contains(hint - k, p)) return wrap(hint - k);
    }
    return -1;
  }

  // Distance from p (inside cell `cell`) along direction `heading` (rad, world frame,
  // counter-clockwise from +x) to the first crossing of a track border, at most `range`.
  double castRay(Vec2 p, double heading, int cell, double range) const {
    const int n = cellCount();
    if (n < 2 || cell < 0) return -1.0;
    const Vec2 d{std::cos(heading), std::sin(heading)};
    enum Portal { kNone, kStart, kEnd };
    Portal entered = kNone;
    double t_now = 0.0;
    // A ray within `range` crosses a bounded number of cells; the cap guards against a
    // degenerate strip.
    for (int visited = 0; visited < 4 * n + 8; ++visited) {
      const Vec2 l0 = left(cell), r0 = right(cell), l1 = left(cell + 1), r1 = right(cell + 1);
      double best_t = HUGE_VAL;
      int best = -1;  // 0 left, 1 right, 2 start portal, 3 end portal
      const Vec2 a[4] = {l0, r0, r0, r1};
      const Vec2 b[4] = {l1, r1, l0, l1};
      for (int e = 0; e < 4; ++e) {
        if ((e == 2 && entered == kStart) || (e == 3 && entered == kEnd)) continue;
        // Only edges the ray leaves through count: this settles rays that start on an
        // edge or pass a corner. Outward is left of the left border, right of the right
        // one, before the start line, after the end line.
        const double side = cross(b[e] - a[e], d);
        if ((e == 0 || e == 2) ? side <= 0 : side >= 0) continue;
        double t = 0.0;
        if (!intersect(p, d, a[e], b[e], t)) continue;
        if (t < t_now - 1e-9) continue;
        // On a tie (the ray through a corner) the border wins: the ray has reached the edge.
        if (t < best_t - 1e-12 || (e < 2 && t <= best_t + 1e-12)) {
          best_t = t;
          best = e;
        }
      }
      if (best < 0) return std::min(t_now, range);  // numerically at a corner: stop here
      if (best_t >= range) return range;
      if (best < 2) return best_t;
      t_now = best_t;
      if (best == 3) {
        cell = wrap(cell + 1);
        entered = kStart;
      } else {
        cell = wrap(cell - 1);
        entered = kEnd;
      }
    }
    return std::min(t_now, range);
  }

 private:
  int wrap(int i) const {
    const int n = static_cast<int>(left_.size());
    i %= n;
    return i < 0 ? i + n : i;
  }
  static double tolArea(Vec2 edge, double tol) { return tol * std::hypot(edge.x, edge.y); }
  // Ray p + t d against segment a + u (b - a), u in [0, 1]; t returned when they meet.
  static bool intersect(Vec2 p, Vec2 d, Vec2 a, Vec2 b, double& t) {
    const Vec2 e = b - a;
    const double den = cross(d, e);
    if (std::fabs(den) < 1e-12) return false;  // parallel
    const Vec2 ap = a - p;
    t = cross(ap, e) / den;
    const double u = cross(ap, d) / den;
    return u >= -1e-9 && u <= 1.0 + 1e-9;
  }

  std::vector<Vec2> left_, right_;
};

}  // namespace rcbc::torcs_driver
