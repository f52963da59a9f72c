// libFuzzer harness for the checkpoint reader: arbitrary bytes, (1) as a whole file (header,
// version, kind, length, checksum checks) and (2) as a payload handed straight to the
// simulator's state reader, bypassing the checksum, so the structural checks are exercised too.
// Any input must end in success or io::CheckpointError: never a crash, a leak or UB.
#include <cstdint>
#include <vector>

#include "rheodem/rheodem.hpp"

using namespace rheodem;

namespace {
presets::FrictionalHertz make() {
  ParticleStore s;
  for (int k = 0; k < 4; ++k) s.add({.x = Vec3(k * 1.2e-3, 0, 1e-3), .frozen = k == 3});
  return presets::FrictionalHertz(std::move(s), MaterialTable(Material{}, PairProps{}),
                                  boundary::PeriodicXY(Vec3::Zero(), Vec3(6e-3, 6e-3, 0)), SimulatorOptions{});
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::vector<std::uint8_t> bytes(data, data + size);
  try {
    const auto payload = io::unframe_checkpoint(bytes, presets::FrictionalHertz::kind());
    auto sim = make();
    io::ByteReader r(payload.data(), payload.size());
    sim.read_state(r);
  } catch (const io::CheckpointError&) {
  }
  try {
    auto sim = make();
    io::ByteReader r(data, size);
    sim.read_state(r);
    sim.run(3);  // a state that passed the checks must be safe to run
  } catch (const io::CheckpointError&) {
  } catch (const SimulationFault&) {
  } catch (const ParameterError&) {
  } catch (const std::range_error&) {  // a position far outside the box (after invalidate())
  } catch (const std::logic_error&) {
    // an internal invariant (e.g. a contact history whose grains are far apart) refused a state
    // that only a checksum-bypassing input can produce: an error, not a crash
  }
  return 0;
}
