#pragma once
// Parsing of command-line values shared by the programs: a value that is not wholly a number is
// a ParameterError naming the flag and the value.
#include <charconv>
#include <cstddef>
#include <set>
#include <string>
#include <vector>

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

// Walks an argument vector flag by flag: each flag at most once, and the value after a flag that
// takes one (a missing value is an error naming the flag).
class FlagWalk {
 public:
  explicit FlagWalk(const std::vector<std::string>& args) : args_(args) {}
  bool done() const { return k_ >= args_.size(); }
  // The next argument, refused when it is a flag already seen.
  const std::string& flag() {
    const std::string& a = args_[k_];
    if (a.rfind("--", 0) == 0 && !seen_.insert(a).second) throw rheodem::ParameterError(a, "given twice", "each flag at most once");
    return a;
  }
  // The value after the current flag.
  const std::string& value() {
    const std::string& a = args_[k_];
    if (k_ + 1 >= args_.size()) throw rheodem::ParameterError(a, "(missing)", "a value after " + a);
    return args_[++k_];
  }
  void advance() { ++k_; }

 private:
  const std::vector<std::string>& args_;
  std::set<std::string> seen_;
  std::size_t k_ = 0;
};

}  // namespace cli
