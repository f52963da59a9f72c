#pragma once
// ParameterError: the one exception type for bad user input. Its message always names the
// parameter, the value given and the allowed range, so a user can fix the input without reading code.
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace rheodem {

class ParameterError : public std::invalid_argument {
 public:
  ParameterError(const std::string& parameter, const std::string& value, const std::string& allowed)
      : std::invalid_argument(parameter + " = " + value + " is out of range; allowed: " + allowed),
        parameter_(parameter) {}
  const std::string& parameter() const noexcept { return parameter_; }

 private:
  std::string parameter_;
};

namespace detail {
inline std::string format_real(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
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
