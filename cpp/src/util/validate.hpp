#pragma once
// Checks used by every validate(): each throws std::invalid_argument with a message that
// names the field and the value ("MillipedeParams.segment_mass must be > 0 (got -1)").

#include <charconv>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace millipede::check {

// The shortest text that reads back as the same value ("-0.03", not "-0.029999999999999999").
template <class T>
std::string show(const T& value) {
  if constexpr (std::is_floating_point_v<T>) {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, value);
    return std::string(buf, r.ptr);
  } else {
    std::ostringstream s;
    s << value;
    return s.str();
  }
}

[[noreturn]] inline void fail(const std::string& field, const std::string& rule, const std::string& got) {
  throw std::invalid_argument(field + " " + rule + " (got " + got + ")");
}

inline void finite(const std::string& field, double v) {
  if (!std::isfinite(v)) fail(field, "must be finite", show(v));
}
inline void positive(const std::string& field, double v) {
  if (!(v > 0.0) || !std::isfinite(v)) fail(field, "must be finite and > 0", show(v));
}
inline void non_negative(const std::string& field, double v) {
  if (!(v >= 0.0) || !std::isfinite(v)) fail(field, "must be finite and >= 0", show(v));
}
// v in (0, hi], finite.
inline void positive_at_most(const std::string& field, double v, double hi) {
  if (!(v > 0.0 && v <= hi)) fail(field, "must be in (0, " + show(hi) + "]", show(v));
}
// v in [0, hi], finite.
inline void non_negative_at_most(const std::string& field, double v, double hi) {
  if (!(v >= 0.0 && v <= hi)) fail(field, "must be in [0, " + show(hi) + "]", show(v));
}
template <class T>
void in_range(const std::string& field, T v, T lo, T hi) {
  if (!(v >= lo && v <= hi)) fail(field, "must be in [" + show(lo) + ", " + show(hi) + "]", show(v));
}
template <class T>
void at_least(const std::string& field, T v, T lo) {
  if (v < lo) fail(field, "must be >= " + show(lo), show(v));
}

}  // namespace millipede::check
