#pragma once
// The programs' JSON output (summary.json of incline and rheodem-analyse, paper_sweep_fit's
// answer) through nlohmann-json: keys in the order written, every double in its shortest form
// that reads back to the same bits, and one null policy: a quantity that could not be computed
// is null, never a sentinel (-1) or a non-finite number. The keys and units of incline's and
// rheodem-analyse's summaries are in docs/summary.schema.json (its version: kSummarySchemaVersion),
// plane_shear's in docs/plane_shear.schema.json (kPlaneShearSchemaVersion).
#include <cmath>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace json_output {

using Json = nlohmann::ordered_json;

// The layout of summary.json: raised when a key is renamed, removed or changes its meaning.
inline constexpr int kSummarySchemaVersion = 1;
// The layout of plane_shear's summary.json, raised on the same rule.
inline constexpr int kPlaneShearSchemaVersion = 1;

// A measured quantity: its value, or null where it is not finite (not computed).
inline Json number(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }
// A quantity that exists only where `defined`: null otherwise, and null where not finite.
inline Json number_if(bool defined, double v) { return defined ? number(v) : Json(nullptr); }
inline Json numbers(const std::vector<double>& v) {
  Json a = Json::array();
  for (double x : v) a.push_back(number(x));
  return a;
}
inline Json strings(const std::vector<std::string>& v) {
  Json a = Json::array();
  for (const auto& s : v) a.push_back(s);
  return a;
}

// The text of a document: two-space indent, a final newline; bytes that are not UTF-8 (a file
// name) become U+FFFD instead of failing the write.
inline std::string text(const Json& j) { return j.dump(2, ' ', false, Json::error_handler_t::replace) + "\n"; }

}  // namespace json_output
