#pragma once
// Parsing of command-line values shared by the programs: a value that is not wholly a number is
// a ParameterError naming the flag and the value.
#include <charconv>
#include <string>

#include "rheodem/core/error.hpp"

namespace cli {

inline double parse_double(const std::string& flag, const std::string& s) {
  double v = 0;
  const char* b = s.data();
  const char* e = s.data() + s.size();
  auto [p, ec] = std::from_chars(b, e, v);
  if (ec != std::errc() || p != e || s.empty())
    throw rheodem::ParameterError(flag, "'" + s + "'", "a number");
  return v;
}
inline long long parse_int(const std::string& flag, const std::string& s) {
  long long v = 0;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size() || s.empty())
    throw rheodem::ParameterError(flag, "'" + s + "'", "an integer");
  return v;
}

}  // namespace cli
