// libFuzzer harness for the command-line parsing of the incline and of rheodem-analyse: the input
// is split at NUL bytes into arguments. Any input must parse or throw ParameterError: never crash.
#include <cstdint>
#include <string>
#include <vector>

#include "../../examples/analyse/options.hpp"
#include "../../examples/incline/options.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<std::string> args(1);
  for (std::size_t k = 0; k < size; ++k) {
    if (data[k] == 0) args.emplace_back();
    else args.back() += static_cast<char>(data[k]);
  }
  try {
    const incline::Options o = incline::parse(args);
    (void)o;
  } catch (const rheodem::ParameterError&) {
  }
  try {
    const analyse::Options o = analyse::parse(args);
    (void)o;
  } catch (const rheodem::ParameterError&) {
  }
  return 0;
}
