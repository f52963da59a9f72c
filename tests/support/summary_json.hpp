#pragma once
// Reading a program's summary.json in the tests: the value at a path of keys, parsed by
// nlohmann-json (a document that does not parse, or a missing key, throws).
#include <cmath>
#include <initializer_list>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

namespace rheodem_test {

inline const nlohmann::json& json_at(const nlohmann::json& doc, std::initializer_list<std::string> path) {
  const nlohmann::json* at = &doc;
  for (const auto& key : path) {
    if (!at->is_object() || !at->contains(key)) throw std::runtime_error("json key not found: " + key);
    at = &(*at)[key];
  }
  return *at;
}
// The value at `path` (e.g. {"results", "bagnold", "relative_residual"}) as text: a string's
// characters, anything else as JSON ("null", "true", "26.0").
inline std::string json_raw(const std::string& json, std::initializer_list<std::string> path) {
  const nlohmann::json doc = nlohmann::json::parse(json);
  const nlohmann::json& v = json_at(doc, path);
  return v.is_string() ? v.get<std::string>() : v.dump();
}
// A number at `path`; null (a quantity not computed) reads as NaN.
inline double json_number(const std::string& json, std::initializer_list<std::string> path) {
  const nlohmann::json doc = nlohmann::json::parse(json);
  const nlohmann::json& v = json_at(doc, path);
  if (v.is_null()) return NAN;
  if (!v.is_number()) throw std::runtime_error("json value is not a number: " + v.dump());
  return v.get<double>();
}

}  // namespace rheodem_test
