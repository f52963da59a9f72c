// The summary's JSON writer: every finite double reads back to the same bits, NaN and inf are
// null, strings are escaped; checked by parsing with Python's json module (an independent
// reader) where /usr/bin/python3 exists, and by strtod on the printed numbers.
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "rheodem/io/json.hpp"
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
  std::ostringstream os;
  {
    rheodem::io::JsonWriter w(os);
    w.begin_object();
    w.array("values", values);
    w.value("not_a_number", NAN).value("infinite", INFINITY);
    w.value("text", std::string("quote \" backslash \\ newline \n tab \t bell \a"));
    w.end_object();
  }
  const std::string js = os.str();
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
  }
  CHECK(k == values.size());
  CHECK(js.find("\"not_a_number\": null") != std::string::npos);
  CHECK(js.find("\"infinite\": null") != std::string::npos);
  // Python's json parses it and finds the same values (repr round-trips doubles too)
  if (std::filesystem::exists("/usr/bin/python3")) {
    const std::string dir = std::string(std::getenv("RHEODEM_TEST_WORKDIR") ? std::getenv("RHEODEM_TEST_WORKDIR")
                                                                            : "/tmp/rheodem_test_work");
    std::filesystem::create_directories(dir);
    { std::ofstream(dir + "/writer.json") << js; }
    const auto r = rheodem_test::run_command("/usr/bin/python3 -c \"import json, sys; d = json.load(open(sys.argv[1])); "
                                             "print(len(d['values']), d['not_a_number'], d['infinite'], repr(d['text']), "
                                             "repr(d['values'][0]))\" " + dir + "/writer.json");
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    CHECK(r.output.find(std::to_string(values.size()) + " None None") == 0);
    CHECK(r.output.find("'quote \" backslash \\\\ newline \\n tab \\t bell \\x07'") != std::string::npos);
    CHECK(r.output.find("0.30000000000000004") != std::string::npos);
  }
}
