// Force for force against LIGGGHTS 3.8 (Debian package `liggghts`): the same two-grain scenarios
// run in both codes; every step's force, torque, velocity and spin of every mobile grain must
// agree within 1e-6 of that quantity's peak over the run. When LIGGGHTS is missing the test
// says so loudly and is reported as skipped (ctest SKIP_RETURN_CODE); CI installs it.
#include <doctest/doctest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>

#include "support/liggghts_runner.hpp"
#include "support/rheodem_scenario.hpp"

using namespace rheodem_test;

namespace {

constexpr double kR = 0.5e-3;

Scenario base(const std::string& name, const std::string& normal, const std::string& tangential,
              const std::string& rolling) {
  Scenario s;
  s.name = name;
  s.normal_model = normal;
  s.tangential_model = tangential;
  s.rolling_model = rolling;
  s.ntypes = 1;
  s.youngs_modulus = {1e6};
  s.poisson_ratio = {0.3};
  s.restitution = {0.5};
  s.friction = {0.5};
  s.rolling_friction = {0.01};
  s.rolling_viscous_damping = {0.3};
  s.characteristic_velocity = 1.0;
  s.box_lo = {-5e-3, -5e-3, -5e-3};
  s.box_hi = {5e-3, 5e-3, 5e-3};
  s.periodic = {true, true, false};
  s.dt = 1e-6;
  s.nsteps = 700;
  s.skin = 0.2e-3;
  return s;
}

ScenarioGrain grain(int id, std::array<double, 3> x, std::array<double, 3> v, std::array<double, 3> w,
                    bool frozen = false) {
  ScenarioGrain g;
  g.id = id;
  g.radius = kR;
  g.density = 2500;
  g.x = x;
  g.v = v;
  g.omega = w;
  g.frozen = frozen;
  return g;
}

Scenario head_on(const std::string& normal) {
  Scenario s = base(normal + "_head_on", normal, "no_history", "off");
  s.grains = {grain(1, {-0.55e-3, 0, 0}, {0.5, 0, 0}, {0, 0, 0}), grain(2, {0.55e-3, 0, 0}, {-0.5, 0, 0}, {0, 0, 0})};
  return s;
}

// Oblique impact with spins: exercises the tangential spring, its Coulomb cap (sliding) and
// rolling resistance, in all three directions.
Scenario oblique(const std::string& normal, const std::string& rolling) {
  Scenario s = base(normal + "_oblique_" + rolling, normal, "history", rolling);
  s.grains = {grain(1, {-0.55e-3, -0.35e-3, 0.1e-3}, {0.6, 0.05, 0.0}, {30, -20, 80}),
              grain(2, {0.55e-3, 0.35e-3, -0.1e-3}, {-0.4, 0.0, 0.02}, {-10, 40, 0})};
  return s;
}

// A mobile grain hitting a glued grain (fix freeze): checks the effective mass convention and
// that the frozen grain stays put.
Scenario glued(const std::string& normal, const std::string& rolling) {
  Scenario s = base(normal + "_glued_" + rolling, normal, "history", rolling);
  s.grains = {grain(1, {-0.2e-3, 0.1e-3, 1.15e-3}, {0.1, 0.0, -0.5}, {0, 25, 0}),
              grain(2, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}, true)};
  s.gravity = {0, 0, -9.81};
  s.nsteps = 900;
  return s;
}

// A spinning grain bouncing on a glued grain; strong gravity brings it back within a few hundred
// steps. With Hertz it flies far enough that LIGGGHTS rebuilds its neighbour list during the
// flight; with Hooke it also leaves the second contact for a short hop, within the list.
Scenario rebound(const std::string& normal) {
  Scenario s = base(normal + "_rebound", normal, "history", "cdt");
  s.grains = {grain(1, {-0.1e-3, 0.05e-3, 1.0e-3}, {0.2, -0.1, -1.0}, {20, 60, -30}),
              grain(2, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}, true)};
  s.gravity = {0, 0, -1000};
  s.nsteps = 2500;
  return s;
}

// A grain sliding and spinning on a flat frictional wall under gravity (fix wall/gran zplane).
Scenario on_wall(const std::string& normal, const std::string& rolling) {
  Scenario s = base(normal + "_wall_" + rolling, normal, "history", rolling);
  s.grains = {grain(1, {0, 0, kR - 1e-6}, {0.1, 0.02, 0}, {0, 50, 10})};
  s.wall.enabled = true;
  s.wall.z0 = 0;
  s.gravity = {0, 0, -9.81};
  s.nsteps = 1500;
  return s;
}

// Number of steps where |F_t| / |F_n| on grain 1 (the dumped force split along the line of
// centres) equals mu_s: the Coulomb cap was reached and the contact slid.
int sliding_steps(const std::vector<TraceRow>& rows, double mu_s) {
  int count = 0;
  for (std::size_t k = 0; k + 1 < rows.size(); k += 2) {
    const auto& a = rows[k];
    const auto& b = rows[k + 1];
    double d[3], r = 0;
    for (int c = 0; c < 3; ++c) {
      d[c] = a.x[c] - b.x[c];
      r += d[c] * d[c];
    }
    r = std::sqrt(r);
    if (r >= 2 * kR) continue;
    double fn = 0;
    for (int c = 0; c < 3; ++c) fn += a.f[c] * d[c] / r;
    double ft2 = 0;
    for (int c = 0; c < 3; ++c) ft2 += std::pow(a.f[c] - fn * d[c] / r, 2);
    if (std::abs(fn) > 1e-4 && std::abs(std::sqrt(ft2) / std::abs(fn) - mu_s) < 1e-9) ++count;
  }
  return count;
}

// The rows of grain `id`, in step order.
std::vector<TraceRow> rows_of(const std::vector<TraceRow>& rows, int id) {
  std::vector<TraceRow> out;
  for (const auto& r : rows)
    if (r.id == id) out.push_back(r);
  return out;
}

struct Peak {
  double f = 0, t = 0, v = 0, w = 0;
};

std::vector<TraceRow> compare(const Scenario& sc) {
  const char* wd = std::getenv("RHEODEM_TEST_WORKDIR");
  const std::string workdir = std::string(wd ? wd : "/tmp/rheodem_test_work") + "/liggghts/" + sc.name;
  const std::vector<TraceRow> ref = run_liggghts(sc, workdir);
  const std::vector<TraceRow> ours = run_rheodem(sc);
  REQUIRE(ref.size() == ours.size());
  std::map<int, bool> frozen;
  for (const auto& g : sc.grains) frozen[g.id] = g.frozen;
  Peak peak;
  auto mag = [](const std::array<double, 3>& a) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); };
  for (const auto& r : ref) {
    if (frozen[r.id]) continue;
    peak.f = std::max(peak.f, mag(r.f));
    peak.t = std::max(peak.t, mag(r.torque));
    peak.v = std::max(peak.v, mag(r.v));
    peak.w = std::max(peak.w, mag(r.omega));
  }
  REQUIRE(peak.f > 0);
  double worst_f = 0, worst_t = 0, worst_v = 0, worst_w = 0, worst_x = 0;
  long worst_step = -1;
  for (std::size_t k = 0; k < ref.size(); ++k) {
    const auto& a = ref[k];
    const auto& b = ours[k];
    REQUIRE(a.step == b.step);
    REQUIRE(a.id == b.id);
    if (frozen[a.id]) {
      for (int c = 0; c < 3; ++c) worst_x = std::max(worst_x, std::abs(a.x[c] - b.x[c]));
      continue;
    }
    for (int c = 0; c < 3; ++c) {
      const double df = std::abs(a.f[c] - b.f[c]) / peak.f;
      if (df > worst_f) worst_step = a.step;
      worst_f = std::max(worst_f, df);
      if (peak.t > 0) worst_t = std::max(worst_t, std::abs(a.torque[c] - b.torque[c]) / peak.t);
      worst_v = std::max(worst_v, std::abs(a.v[c] - b.v[c]) / peak.v);
      if (peak.w > 0) worst_w = std::max(worst_w, std::abs(a.omega[c] - b.omega[c]) / peak.w);
      worst_x = std::max(worst_x, std::abs(a.x[c] - b.x[c]));
    }
  }
  std::printf("%-28s peak |F| %.4e N  max rel. deviation: F %.2e (step %ld)  T %.2e  v %.2e  w %.2e  |dx| %.2e m\n",
              sc.name.c_str(), peak.f, worst_f, worst_step, worst_t, worst_v, worst_w, worst_x);
  CAPTURE(sc.name);
  CHECK(worst_f < 1e-6);
  CHECK(worst_t < 1e-6);
  CHECK(worst_v < 1e-6);
  CHECK(worst_w < 1e-6);
  CHECK(worst_x < 1e-6 * kR);
  return ref;
}

}  // namespace

TEST_CASE("LIGGGHTS force for force: head-on impacts (hertz, hooke)") {
  if (!liggghts_available()) {
    std::fprintf(stderr, "\n*** SKIPPED: LIGGGHTS not found (apt-get install liggghts). The force-for-force "
                         "comparison did NOT run. ***\n\n");
    std::exit(77);
  }
  // Both codes must show the impact itself: grain 1 comes in at +0.5 m/s and leaves at -e 0.5 m/s
  // (e = 0.5; Hertz's damping gives it to within a few per cent, Hooke's exactly).
  for (const char* law : {"hertz", "hooke"}) {
    const auto g1 = rows_of(compare(head_on(law)), 1);
    CAPTURE(law);
    REQUIRE(g1.size() > 2);
    CHECK(g1.front().v[0] > 0.49);
    CHECK(g1.back().v[0] < -0.23);
    CHECK(g1.back().v[0] > -0.27);
  }
}

TEST_CASE("LIGGGHTS force for force: oblique impacts with sliding and rolling friction") {
  if (!liggghts_available()) std::exit(77);
  // The oblique impact must actually slide (reach the Coulomb cap), or it tests only the spring.
  const auto trace = compare(oblique("hertz", "cdt"));
  CHECK(sliding_steps(trace, 0.5) >= 10);
  compare(oblique("hooke", "cdt"));
  compare(oblique("hertz", "epsd"));
  compare(oblique("hertz", "off"));
}

TEST_CASE("LIGGGHTS force for force: a grain against a glued grain (fix freeze)") {
  if (!liggghts_available()) std::exit(77);
  // The falling grain bounces off the glued one, which does not move.
  for (const auto& sc : {glued("hertz", "cdt"), glued("hooke", "cdt"), glued("hertz", "epsd")}) {
    const auto trace = compare(sc);
    const auto g1 = rows_of(trace, 1), g2 = rows_of(trace, 2);
    CAPTURE(sc.name);
    REQUIRE(g1.size() > 2);
    REQUIRE(g2.size() == g1.size());
    CHECK(g1.front().v[2] < -0.49);
    CHECK(g1.back().v[2] > 0.1);
    for (int c = 0; c < 3; ++c) CHECK(g2.back().x[c] == g2.front().x[c]);
  }
}

// Steps at which grains 1 and 2 start touching (the first step of each contact), in a trace.
std::vector<long> contact_starts(const std::vector<TraceRow>& rows) {
  const auto g1 = rows_of(rows, 1), g2 = rows_of(rows, 2);
  std::vector<long> out;
  bool was = false;
  for (std::size_t k = 0; k < g1.size() && k < g2.size(); ++k) {
    double r2 = 0;
    for (int c = 0; c < 3; ++c) r2 += (g1[k].x[c] - g2[k].x[c]) * (g1[k].x[c] - g2[k].x[c]);
    const bool touching = r2 < 4 * kR * kR;
    if (touching && !was) out.push_back(g1[k].step);
    was = touching;
  }
  return out;
}

TEST_CASE("LIGGGHTS force for force: a grain that leaves a contact and comes back") {
  if (!liggghts_available()) std::exit(77);
  // Hertz: contact, a flight during which LIGGGHTS rebuilds its neighbour list, a new contact.
  // Both codes start the new contact without a tangential history: the same forces throughout.
  const auto hertz = compare(rebound("hertz"));
  CHECK(contact_starts(hertz).size() == 2);
  // Hooke: the same, then a short hop off the second contact, within LIGGGHTS's neighbour list.
  // LIGGGHTS 3.8 then resumes the contact with the spring the grain left with: it clears a
  // pair's history only when the pair leaves the list at a rebuild. rheodem starts every new
  // contact from zero, as a contact that formed anew has no memory (docs/contact-models.md). The
  // two agree to rounding up to that step, and differ from it on.
  const Scenario sc = rebound("hooke");
  const char* wd = std::getenv("RHEODEM_TEST_WORKDIR");
  const auto ref = run_liggghts(sc, std::string(wd ? wd : "/tmp/rheodem_test_work") + "/liggghts/" + sc.name);
  const auto ours = run_rheodem(sc);
  REQUIRE(ref.size() == ours.size());
  const auto starts = contact_starts(ref);
  REQUIRE(starts.size() == 3);
  double peak = 0;
  for (const auto& r : ref)
    if (r.id == 1) peak = std::max(peak, std::sqrt(r.f[0] * r.f[0] + r.f[1] * r.f[1] + r.f[2] * r.f[2]));
  long first_deviation = -1;
  for (std::size_t k = 0; k < ref.size() && first_deviation < 0; ++k)
    if (ref[k].id == 1)
      for (int c = 0; c < 3; ++c)
        if (std::abs(ref[k].f[c] - ours[k].f[c]) > 1e-6 * peak) first_deviation = ref[k].step;
  CAPTURE(starts[1]);
  CAPTURE(starts[2]);
  CHECK(first_deviation == starts[2]);
}

TEST_CASE("LIGGGHTS force for force: sliding and rolling on a flat wall (fix wall/gran)") {
  if (!liggghts_available()) std::exit(77);
  // The wall's friction acts: the sliding grain slows down and spins up towards rolling.
  for (const auto& sc : {on_wall("hertz", "cdt"), on_wall("hooke", "cdt"), on_wall("hertz", "epsd")}) {
    const auto g1 = rows_of(compare(sc), 1);
    CAPTURE(sc.name);
    REQUIRE(g1.size() > 2);
    MESSAGE("v_x " << g1.front().v[0] << " -> " << g1.back().v[0] << ", w_y " << g1.front().omega[1] << " -> "
                   << g1.back().omega[1]);
    CHECK(g1.back().v[0] < g1.front().v[0] - 1e-3);
    CHECK(g1.back().omega[1] > g1.front().omega[1]);
  }
}
