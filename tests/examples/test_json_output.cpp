// The programs' JSON output (examples/common/json_output.hpp, nlohmann-json): every finite double
// reads back to the same bits, a non-finite one is null, strings are escaped, bytes that are not
// UTF-8 do not fail the write; checked by strtod on the printed numbers and by Python's json module
// (an independent reader).
#include <doctest/doctest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "../../examples/common/json_output.hpp"
#include "support/run_command.hpp"

TEST_CASE("JSON numbers read back to the same double; NaN and inf are null; strings escaped") {
  std::mt19937_64 rng(9);
  std::vector<double> values = {0.1 + 0.2, 1.0 / 3.0, 6.84157448e-06, 1e-300, 5e-324, 1.7976931348623157e308, -0.0, 24.0};
  for (int k = 0; k < 200; ++k) {
    double v;
    const std::uint64_t bits = rng();
    std::memcpy(&v, &bits, sizeof v);
    if (std::isfinite(v)) values.push_back(v);
  }
  json_output::Json j;
  j["values"] = json_output::numbers(values);
  j["not_a_number"] = json_output::number(NAN);
  j["infinite"] = json_output::number(-INFINITY);
  j["undefined"] = json_output::number_if(false, 1.5);
  j["text"] = "quote \" backslash \\ newline \n tab \t bell \a";
  j["not_utf8"] = std::string("run\xff");
  const std::string js = json_output::text(j);
  // every printed number, in order, back through strtod: the same bits
  const auto a = js.find('['), b = js.find(']');
  REQUIRE(a != std::string::npos);
  std::string inner = js.substr(a + 1, b - a - 1);
  for (char& c : inner)
    if (c == ',') c = ' ';
  std::istringstream nums(inner);
  std::size_t k = 0;
  for (std::string t; nums >> t; ++k) {
    REQUIRE(k < values.size());
    const double back = std::strtod(t.c_str(), nullptr);
    CAPTURE(t);
    CHECK(std::memcmp(&back, &values[k], sizeof back) == 0);
    CHECK(t.size() <= 24);  // at most 17 significant digits, sign, point, exponent
  }
  CHECK(k == values.size());
  CHECK(js.find("0.30000000000000004") != std::string::npos);  // shortest form, not %.17g's 0.30000000000000004441
  CHECK(js.find("\"not_a_number\": null") != std::string::npos);
  CHECK(js.find("\"infinite\": null") != std::string::npos);
  CHECK(js.find("\"undefined\": null") != std::string::npos);
  // Python's json parses it and finds the same values (repr round-trips doubles too)
  const std::string dir = std::string(std::getenv("RHEODEM_TEST_WORKDIR") ? std::getenv("RHEODEM_TEST_WORKDIR")
                                                                          : "/tmp/rheodem_test_work");
  std::filesystem::create_directories(dir);
  { std::ofstream(dir + "/writer.json") << js; }
  const auto r = rheodem_test::run_command(
      "/usr/bin/python3 -c \"import json, sys; d = json.load(open(sys.argv[1])); v = [float.fromhex(x) for x in sys.argv[2:]]; "
      "print(len(d['values']), d['values'] == v, d['not_a_number'], d['infinite'], repr(d['text']), ascii(d['not_utf8']))\" " +
      dir + "/writer.json " + [&] {
        std::string hex;
        char buf[40];
        for (double v : values) {
          std::snprintf(buf, sizeof buf, "%a ", v);
          hex += buf;
        }
        return hex;
      }());
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(r.output.find(std::to_string(values.size()) + " True None None") == 0);
  CHECK(r.output.find("'quote \" backslash \\\\ newline \\n tab \\t bell \\x07'") != std::string::npos);
  CHECK(r.output.find("'run\\ufffd'") != std::string::npos);
}
