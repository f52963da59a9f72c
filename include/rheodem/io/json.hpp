#pragma once
// A small JSON writer for summaries: nested objects and arrays, numbers in their shortest form
// that reads back to the same double, NaN/inf written as null (JSON has no such numbers),
// strings escaped.
#include <charconv>
#include <cmath>
#include <cstdio>
#include <ostream>
#include <string>
#include <vector>

namespace rheodem::io {

class JsonWriter {
 public:
  explicit JsonWriter(std::ostream& os) : os_(os) {}

  JsonWriter& begin_object(const std::string& key = "") { return open(key, '{'); }
  JsonWriter& end_object() { return close('}'); }
  JsonWriter& begin_array(const std::string& key = "") { return open(key, '['); }
  JsonWriter& end_array() { return close(']'); }

  JsonWriter& value(const std::string& key, double v) {
    prefix(key);
    if (!std::isfinite(v)) {
      os_ << "null";
    } else {
      char buf[32];
      const auto r = std::to_chars(buf, buf + sizeof buf, v);  // shortest round trip
      os_.write(buf, r.ptr - buf);
    }
    return *this;
  }
  JsonWriter& value(const std::string& key, long long v) {
    prefix(key);
    os_ << v;
    return *this;
  }
  JsonWriter& value(const std::string& key, int v) { return value(key, static_cast<long long>(v)); }
  JsonWriter& value(const std::string& key, std::size_t v) { return value(key, static_cast<long long>(v)); }
  JsonWriter& value(const std::string& key, bool v) {
    prefix(key);
    os_ << (v ? "true" : "false");
    return *this;
  }
  JsonWriter& value(const std::string& key, const std::string& v) {
    prefix(key);
    os_ << quote(v);
    return *this;
  }
  JsonWriter& value(const std::string& key, const char* v) { return value(key, std::string(v)); }
  JsonWriter& null(const std::string& key) {  // a quantity that does not apply or could not be computed
    prefix(key);
    os_ << "null";
    return *this;
  }
  JsonWriter& array(const std::string& key, const std::vector<double>& v) {
    begin_array(key);
    for (double x : v) value("", x);
    return end_array();
  }

  static std::string quote(const std::string& s) {
    std::string o = "\"";
    for (char c : s) {
      switch (c) {
        case '"': o += "\\\""; break;
        case '\\': o += "\\\\"; break;
        case '\n': o += "\\n"; break;
        case '\t': o += "\\t"; break;
        default:
          if (static_cast<unsigned char>(c) < 0x20) {
            char b[8];
            std::snprintf(b, sizeof b, "\\u%04x", c);
            o += b;
          } else {
            o += c;
          }
      }
    }
    return o + "\"";
  }

 private:
  JsonWriter& open(const std::string& key, char c) {
    prefix(key);
    os_ << c;
    first_.push_back(true);
    return *this;
  }
  JsonWriter& close(char c) {
    first_.pop_back();
    os_ << "\n" << std::string(2 * first_.size(), ' ') << c;
    if (first_.empty()) os_ << "\n";
    return *this;
  }
  void prefix(const std::string& key) {
    if (!first_.empty()) {
      if (!first_.back()) os_ << ",";
      first_.back() = false;
      os_ << "\n" << std::string(2 * first_.size(), ' ');
    }
    if (!key.empty()) os_ << quote(key) << ": ";
  }
  std::ostream& os_;
  std::vector<bool> first_;
};

}  // namespace rheodem::io
