#pragma once
// ParameterError: the one exception type for bad user input. Its message always names the
// parameter, the value given and the allowed range, so a user can fix the input without reading code.
#include <charconv>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace rheodem {

class ParameterError : public std::invalid_argument {
 public:
  ParameterError(const std::string& parameter, const std::string& value, const std::string& allowed)
      : std::invalid_argument(parameter + " = " + value + " is out of range; allowed: " + allowed),
        parameter_(parameter),
        value_(value),
        allowed_(allowed) {}
  const std::string& parameter() const noexcept { return parameter_; }
  // The same error under the name the user knows (a program's flag for the library's name).
  ParameterError renamed(const std::string& name) const { return ParameterError(name, value_, allowed_); }

 private:
  std::string parameter_, value_, allowed_;
};

namespace detail {
// The shortest text that reads back as exactly v, so a limit printed in a message can be passed
// back as the value and is accepted.
inline std::string format_real(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}
// Six significant digits, for numbers a message reports but nobody passes back.
inline std::string format_short(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}
}  // namespace detail

// Throws ParameterError unless lo <= v <= hi (each bound may be open). NaN always fails.
inline void require_range(const std::string& name, double v, double lo, double hi, bool lo_open = false,
                          bool hi_open = false, const std::string& unit = "") {
  const bool ok = !std::isnan(v) && (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  if (!ok) {
    std::string range = std::string(lo_open ? "(" : "[") + detail::format_real(lo) + ", " +
                        (std::isinf(hi) ? std::string("inf") : detail::format_real(hi)) + (hi_open ? ")" : "]");
    if (!unit.empty()) range += " " + unit;
    throw ParameterError(name, detail::format_real(v) + (unit.empty() ? "" : " " + unit), range);
  }
}
inline void require_positive(const std::string& name, double v, const std::string& unit = "") {
  require_range(name, v, 0.0, INFINITY, true, true, unit);
}

}  // namespace rheodem
