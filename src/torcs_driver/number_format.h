// SPDX-License-Identifier: GPL-2.0-or-later
#pragma once
// Writes a double as printf's "%.<P>g" would, for the numbers an SCR state holds, several
// times faster than snprintf or std::to_chars (formatting was the largest part of the
// module's own time per tick). Values whose %g form needs an exponent (|v| < 1e-4 or
// rounding to >= 10^P), near-ties and non-finite ones go through std::to_chars (exact).
// Header-only and free of TORCS headers, so the unit tests check it against snprintf.
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <system_error>

namespace rcbc::torcs_driver {

// Appends the text to buf (at least 32 bytes) and returns the number of bytes written.
// precision: significant digits, 1..15.
inline int formatGeneral(double v, int precision, char* buf) {
  static constexpr double kPow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9, 1e10,
                                      1e11, 1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20};
  static constexpr std::uint64_t kPow10i[] = {1ull,
                                              10ull,
                                              100ull,
                                              1000ull,
                                              10000ull,
                                              100000ull,
                                              1000000ull,
                                              10000000ull,
                                              100000000ull,
                                              1000000000ull,
                                              10000000000ull,
                                              100000000000ull,
                                              1000000000000ull,
                                              10000000000000ull,
                                              100000000000000ull,
                                              1000000000000000ull};
  auto fallback = [&] {
    const auto r = std::to_chars(buf, buf + 32, v, std::chars_format::general, precision);
    return r.ec == std::errc() ? static_cast<int>(r.ptr - buf) : 0;
  };
  if (precision < 1 || precision > 15 || !std::isfinite(v)) return fallback();
  if (v == 0.0) {
    if (!std::signbit(v)) {
      buf[0] = '0';
      return 1;
    }
    std::memcpy(buf, "-0", 2);
    return 2;
  }
  const bool negative = v < 0;
  const double a = negative ? -v : v;
  if (a < 1e-4 || a >= kPow10[precision]) return fallback();
  int e = precision - 1;  // decimal exponent of the leading digit
  while (e > -4 && a < (e >= 0 ? kPow10[e] : 1.0 / kPow10[-e])) --e;
  const double scaled = a * kPow10[precision - 1 - e];
  // Near a decimal tie the product's rounding error could decide it the wrong way: let
  // the exact algorithm decide (rare).
  if (std::fabs(scaled - std::floor(scaled) - 0.5) < 1e-6) return fallback();
  std::uint64_t m = static_cast<std::uint64_t>(std::llround(scaled));
  if (m >= kPow10i[precision]) {  // rounded up to the next power of ten
    ++e;
    if (e >= precision) return fallback();
    m = kPow10i[precision - 1];
  }
  char digits[16];
  for (int i = precision - 1; i >= 0; --i, m /= 10) digits[i] = static_cast<char>('0' + m % 10);
  int n = 0;
  if (negative) buf[n++] = '-';
  int last = precision - 1;  // drop trailing zeros of the fraction
  const int int_digits = e >= 0 ? e + 1 : 0;
  while (last >= int_digits && digits[last] == '0') --last;
  if (e >= 0) {
    std::memcpy(buf + n, digits, static_cast<std::size_t>(int_digits));
    n += int_digits;
    if (last >= int_digits) {
      buf[n++] = '.';
      const int frac = last - int_digits + 1;
      std::memcpy(buf + n, digits + int_digits, static_cast<std::size_t>(frac));
      n += frac;
    }
  } else {
    buf[n++] = '0';
    buf[n++] = '.';
    for (int z = 0; z < -e - 1; ++z) buf[n++] = '0';
    std::memcpy(buf + n, digits, static_cast<std::size_t>(last + 1));
    n += last + 1;
  }
  return n;
}

}  // namespace rcbc::torcs_driver
