// Chung & Ooi (2011), "Benchmark tests for verifying discrete element modelling codes at particle
// impact level", Granular Matter 13:643-656, tests 1-8, run with both compositions:
//   LIGGGHTS-exact: presets::LiggghtsHertz (Hertz, tangential history, cdt; mu_r = 0 here)
//   consistent:     presets::ConsistentHertz (HertzClamped, SlidingCapped with lever R, cdt)
// Each quantity is checked against a closed form (the paper's own references are Hertz theory
// and rigid-body impact theory); where one composition is known to miss it, the test checks that
// it does miss it, so the difference between the two is a tested fact. Parameters and where they
// come from: docs/contact-models.md ("Chung & Ooi"); those we could not verify are marked there.
//
// Closed forms used (sphere of radius R, mass m, I = 2/5 m R^2; two bodies: m* = m1 m2/(m1+m2),
// R* = R1 R2/(R1+R2); E* = Y* of core/material.hpp, G* likewise):
//   Hertz, elastic: d_max = (15 m* v^2 / (16 E* sqrt(R*)))^{2/5},  F_max = 4/3 E* sqrt(R*) d_max^{3/2},
//                   t_c = 2.9432 d_max / v  (= 2.868 (m*^2/(R* E*^2 v))^{1/5}; the paper's 2.87)
//   rigid-body oblique impact with Coulomb friction mu, normal impulse J_n = m* (1 + e) v_n:
//     the contact point's slip changes by 7/2 J_t / m* at most, so it slides throughout when
//     |slip_0| > 7/2 mu (1 + e) v_n, and then J_t = mu J_n against the slip:
//       dv_t = J_t / m,  dw = R n x J_t / I  (per body; |dw| = 5 mu (1+e) v_n m*/(2 R m))
//   sphere on a wall, any regime: the angular momentum about the contact point,
//     m R v_t + I w (the component along t x n), is conserved when the lever arm is R.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "rheodem/rheodem.hpp"

using namespace rheodem;

namespace {

using Liggghts = presets::LiggghtsHertz;
using Consistent = presets::ConsistentHertz;
constexpr double pi = std::numbers::pi;

double rel_err(double got, double want) { return std::abs(got - want) / std::abs(want); }

struct Body {
  double radius;
  Material mat;
  Vec3 v = Vec3::Zero(), w = Vec3::Zero();
  double mass() const { return 4.0 / 3.0 * pi * radius * radius * radius * mat.density; }
  double inertia() const { return 0.4 * mass() * radius * radius; }
};

struct Outcome {
  Vec3 x[2], v[2], w[2];     // after the impact: body a, body b (b unused for a wall)
  double contact_time = 0;   // s, steps with overlap
  double max_overlap = 0;    // m
  double max_fn = 0;         // N, normal force on a
  double min_fn = 0;         // N, most attractive normal force on a during the contact
  Vec3 x0[2];                // initial positions
};

// Body a falls onto body b (b == nullptr: a flat wall of material `wall` at z = 0) along -z.
// Both touch after two steps; the run ends when they separate.
template <class Sim>
Outcome impact(Body a, const Body* b, const Material& wall, PairProps pp, int steps_per_contact = 2000) {
  const Material& mb = b ? b->mat : wall;
  const double r_eff = b ? a.radius * b->radius / (a.radius + b->radius) : a.radius;
  const double m_eff = b ? a.mass() * b->mass() / (a.mass() + b->mass()) : a.mass();
  const double v_rel = std::abs(a.v[2] - (b ? b->v[2] : 0.0));
  const double y = y_eff(a.mat, mb);
  const double d_max = std::pow(15.0 * m_eff * v_rel * v_rel / (16.0 * y * std::sqrt(r_eff)), 0.4);
  const double dt = 2.9432 * d_max / v_rel / steps_per_contact;
  const double gap = 2.0 * v_rel * dt;
  ParticleStore s;
  const double zb = b ? 0.0 : -1.0;  // (no second grain over a wall)
  const double za = b ? a.radius + b->radius + gap : a.radius + gap;
  s.add({.x = Vec3(0, 0, za), .v = a.v, .omega = a.w, .radius = a.radius, .density = a.mat.density, .type = 0});
  if (b) s.add({.x = Vec3(0, 0, zb), .v = b->v, .omega = b->w, .radius = b->radius, .density = b->mat.density, .type = 1});
  const double rmax = std::max(a.radius, b ? b->radius : 0.0);
  const double half = 5.0 * rmax;
  boundary::PeriodicXY box(Vec3(-half, -half, 0), Vec3(half, half, 0));
  if (!b) box.add_wall({0.0, +1, 1});
  MaterialTable mats({a.mat, mb}, {pp, pp, pp, pp});
  Sim sim(std::move(s), mats, box, SimulatorOptions{.dt = dt, .skin = 0.1 * rmax});
  Outcome out;
  bool touched = false;
  for (int n = 0; n < 40 * steps_per_contact; ++n) {
    sim.step();
    const auto& p = sim.particles();
    const std::uint32_t ia = sim.index_of(0);
    Vec3 nrm(0, 0, 1);
    double overlap = a.radius - p.x[ia][2];
    if (b) {
      const std::uint32_t ib = sim.index_of(1);
      Vec3 d = p.x[ia] - p.x[ib];  // (the grains stay within half a box of each other)
      nrm = d.normalized();
      overlap = a.radius + b->radius - d.norm();
    }
    if (overlap > 0) {
      touched = true;
      out.contact_time += dt;
      out.max_overlap = std::max(out.max_overlap, overlap);
      const double fn = p.force[ia].dot(nrm);
      out.max_fn = std::max(out.max_fn, fn);
      out.min_fn = std::min(out.min_fn, fn);
    } else if (touched) {
      break;
    }
  }
  REQUIRE(touched);
  const auto& p = sim.particles();
  out.x[0] = p.x[sim.index_of(0)], out.v[0] = p.v[sim.index_of(0)], out.w[0] = p.omega[sim.index_of(0)];
  if (b) out.x[1] = p.x[sim.index_of(1)], out.v[1] = p.v[sim.index_of(1)], out.w[1] = p.omega[sim.index_of(1)];
  out.x0[0] = Vec3(0, 0, za), out.x0[1] = Vec3(0, 0, zb);
  return out;
}

// The rigid-body gross-sliding outcome of a (on b, or on a wall): the friction impulse on a
// opposes the initial slip of a's contact point; b gets the opposite one.
struct Sliding {
  Vec3 dv[2], dw[2];
  double psi;  // |slip_0| / (mu (1 + e) v_n): sliding throughout when > 7/2
};
Sliding gross_sliding(const Body& a, const Body* b, double mu, double e) {
  const Vec3 n(0, 0, 1);  // from b to a
  const Vec3 vb = b ? b->v : Vec3::Zero(), wb = b ? b->w : Vec3::Zero();
  const double rb = b ? b->radius : 0.0;
  const Vec3 vr = a.v - vb;
  const double vn = -vr.dot(n);
  const Vec3 slip = (vr + vn * n) - (a.radius * a.w + rb * wb).cross(n);
  const double m_eff = b ? a.mass() * b->mass() / (a.mass() + b->mass()) : a.mass();
  const Vec3 jt = -mu * m_eff * (1 + e) * vn * slip.normalized();
  Sliding s;
  s.dv[0] = jt / a.mass();
  s.dw[0] = (-a.radius * n).cross(jt) / a.inertia();
  if (b) {
    s.dv[1] = -jt / b->mass();
    s.dw[1] = (rb * n).cross(-jt) / b->inertia();
  }
  s.psi = slip.norm() / (mu * (1 + e) * vn);
  return s;
}

// Measured normal restitution of a on a wall / against b.
double restitution(const Body& a, const Body* b, const Outcome& o) {
  const double before = a.v[2] - (b ? b->v[2] : 0.0);
  const double after = o.v[0][2] - (b ? o.v[1][2] : 0.0);
  return -after / before;
}

// Relative errors of the gross-sliding changes of a's tangential velocity and spin, with the
// closed form taken at the measured e (so it checks J_t = mu J_n, not the normal calibration).
struct SlidingError {
  double dv, dw, psi;
};
SlidingError sliding_error(const Body& a, const Body* b, double mu, const Outcome& o) {
  const Sliding s = gross_sliding(a, b, mu, restitution(a, b, o));
  return {rel_err(o.v[0][0] - a.v[0], s.dv[0][0]), rel_err(o.w[0][1] - a.w[1], s.dw[0][1]), s.psi};
}

// Change of a's angular momentum about the contact point on a wall, m R v_x + I w_y, relative to
// the friction impulse scale m mu (1 + e) v_n R.
double contact_point_momentum_error(const Body& a, double mu, double e, const Outcome& o) {
  const double before = a.mass() * a.radius * a.v[0] + a.inertia() * a.w[1];
  const double after = a.mass() * a.radius * o.v[0][0] + a.inertia() * o.w[0][1];
  return std::abs(after - before) / (a.mass() * mu * (1 + e) * std::abs(a.v[2]) * a.radius);
}

// Materials (docs/contact-models.md lists their sources).
const Material glass{4.8e10, 0.20, 2800}, limestone{2.0e10, 0.25, 2500};
const Material al_alloy_t2{7.0e10, 0.30, 2699}, mg_alloy{4.0e10, 0.35, 1800};
const Material al_oxide{3.8e11, 0.23, 4000}, cast_iron{1.0e11, 0.25, 7000}, al_alloy{7.0e10, 0.33, 2700};
const Material steel{2.08e11, 0.30, 7850}, polyethylene{1.0e9, 0.40, 1400};

// Hertz's closed forms for a normal impact at relative speed v.
struct HertzForms {
  double d_max, f_max, t_c;
};
HertzForms hertz_forms(const Body& a, const Body* b, const Material& wall, double v) {
  const double r_eff = b ? a.radius * b->radius / (a.radius + b->radius) : a.radius;
  const double m_eff = b ? a.mass() * b->mass() / (a.mass() + b->mass()) : a.mass();
  const double y = y_eff(a.mat, b ? b->mat : wall);
  const double d = std::pow(15.0 * m_eff * v * v / (16.0 * y * std::sqrt(r_eff)), 0.4);
  return {d, 4.0 / 3.0 * y * std::sqrt(r_eff) * std::pow(d, 1.5), 2.9432 * d / v};
}

template <class Sim>
Outcome check_elastic_normal(const Body& a, const Body* b, const Material& wall, const std::string& what) {
  CAPTURE(what);
  const double v = std::abs(a.v[2] - (b ? b->v[2] : 0.0));
  const Outcome o = impact<Sim>(a, b, wall, PairProps{1.0, 0.0, 0.0, 0.0}, 4000);
  const HertzForms h = hertz_forms(a, b, wall, v);
  MESSAGE(what << ": d_max " << o.max_overlap / h.d_max - 1 << ", F_max " << o.max_fn / h.f_max - 1 << ", t_c "
               << o.contact_time / h.t_c - 1 << ", e " << restitution(a, b, o) - 1);
  // Sampled every t_c/4000: the peak values are off by O((dt/t_c)^2), the contact time by up
  // to one step (2.5e-4); e = 1 within the integrator's energy error.
  CHECK(rel_err(o.max_overlap, h.d_max) < 1e-4);
  CHECK(rel_err(o.max_fn, h.f_max) < 1e-4);
  CHECK(rel_err(o.contact_time, h.t_c) < 5e-4);
  CHECK(rel_err(restitution(a, b, o), 1.0) < 1e-5);
  CHECK(rel_err(2.9432 * std::pow(15.0 / 16.0, 0.4), 2.87) < 1e-3);  // the paper's constant
  return o;
}
// With e = 1 and no friction the compositions compute the same Hertz force (no clamp acts, no
// lever arm matters): their impacts must agree to rounding.
void check_same_impact(const Outcome& lig, const Outcome& con) {
  CHECK(rel_err(con.max_overlap, lig.max_overlap) < 1e-12);
  CHECK(rel_err(con.max_fn, lig.max_fn) < 1e-12);
  CHECK(con.contact_time == lig.contact_time);
  CHECK(rel_err(con.v[0][2], lig.v[0][2]) < 1e-12);
}

}  // namespace

TEST_CASE("Chung-Ooi 1: elastic normal impact of two identical spheres (both compositions pass)") {
  // e = 1 and no friction: the two compositions compute the same Hertz force.
  for (const Material& m : {glass, limestone}) {
    Body a{0.010, m, Vec3(0, 0, -10.0)}, b{0.010, m, Vec3(0, 0, 10.0)};
    const Outcome lig = check_elastic_normal<Liggghts>(a, &b, m, "liggghts");
    check_same_impact(lig, check_elastic_normal<Consistent>(a, &b, m, "consistent"));
    // identical spheres, e = 1: they exchange their velocities
    CHECK(lig.v[0][2] == doctest::Approx(b.v[2]).epsilon(1e-5));
    CHECK(lig.v[1][2] == doctest::Approx(a.v[2]).epsilon(1e-5));
  }
}

TEST_CASE("Chung-Ooi 2: elastic normal impact of a sphere on a rigid plane (both compositions pass)") {
  // The plane is rigid (Material::rigid(): Y = infinity), so E* = E/(1 - nu^2) exactly.
  for (const Material& m : {al_alloy_t2, mg_alloy}) {
    Body a{0.10, m, Vec3(0, 0, -0.2)};
    const Outcome lig = check_elastic_normal<Liggghts>(a, nullptr, Material::rigid(), "liggghts");
    check_same_impact(lig, check_elastic_normal<Consistent>(a, nullptr, Material::rigid(), "consistent"));
    CHECK(lig.v[0][2] == doctest::Approx(-a.v[2]).epsilon(1e-5));  // e = 1: it leaves as fast as it came
  }
}

TEST_CASE("Chung-Ooi 3: restitution sweep on a rigid plane; only the consistent law never attracts") {
  // Both laws are calibrated to return e: LIGGGHTS's beta(e) is exact for its unclamped law (the
  // force turns attractive near the end), HertzClamped's zeta(e) for the clamped one. Measured
  // e is within 5e-4 at t_c/2000 (the step's error, largest at e = 0.2); bound 1e-3.
  for (const Material& m : {al_oxide, cast_iron}) {
    for (double e : {0.2, 0.4, 0.6, 0.8, 1.0}) {
      CAPTURE(e);
      Body a{0.0025, m, Vec3(0, 0, -3.9)};
      const Outcome lig = impact<Liggghts>(a, nullptr, Material::rigid(), PairProps{e, 0, 0, 0});
      const Outcome con = impact<Consistent>(a, nullptr, Material::rigid(), PairProps{e, 0, 0, 0});
      MESSAGE("e " << e << ": liggghts " << restitution(a, nullptr, lig) << " (min F_n/F_max "
                   << lig.min_fn / lig.max_fn << "), consistent " << restitution(a, nullptr, con));
      CHECK(rel_err(restitution(a, nullptr, lig), e) < 1e-3);
      CHECK(rel_err(restitution(a, nullptr, con), e) < 1e-3);
      CHECK(con.min_fn >= 0.0);
      if (e < 1.0) CHECK(lig.min_fn < -1e-3 * lig.max_fn);  // LIGGGHTS pulls the grain back
    }
  }
  // The Tsuji calibration used with the clamp would miss e (0.55 for 0.5): the reason for zeta(e).
  CHECK(contact::clamped_hertz_restitution(-beta_from_restitution(0.5)) > 0.54);
  CHECK(rel_err(contact::clamped_hertz_restitution(contact::clamped_hertz_damping(0.5)), 0.5) < 1e-9);
}

namespace {

// One oblique or spinning impact with both compositions: the gross-sliding errors of a's
// tangential velocity and spin change (closed form at the measured e), and the change of a's
// angular momentum about the contact point (walls only).
struct Row {
  double psi, e_lig, e_con;
  SlidingError lig, con;
  double lmom_lig = 0, lmom_con = 0;
};
Row both(const Body& a, const Body* b, const Material& wall, double mu, double e) {
  const PairProps pp{e, mu, 0.0, 0.0};
  const Outcome lig = impact<Liggghts>(a, b, wall, pp);
  const Outcome con = impact<Consistent>(a, b, wall, pp);
  Row r{gross_sliding(a, b, mu, e).psi, restitution(a, b, lig), restitution(a, b, con),
        sliding_error(a, b, mu, lig), sliding_error(a, b, mu, con)};
  if (!b) {
    r.lmom_lig = contact_point_momentum_error(a, mu, e, lig);
    r.lmom_con = contact_point_momentum_error(a, mu, e, con);
  }
  MESSAGE("psi " << r.psi << "  liggghts: e " << r.e_lig << " dv " << r.lig.dv << " dw " << r.lig.dw << " L_P "
                 << r.lmom_lig << "  consistent: e " << r.e_con << " dv " << r.con.dv << " dw " << r.con.dw << " L_P "
                 << r.lmom_con);
  return r;
}

// Sliding throughout needs psi > 7/2; the closed form is tested from psi >= 4, where the short
// stick at the start of the contact (tangential compliance) costs less than 1e-3.
constexpr double kSlidingPsi = 4.0;
// Tolerances: the gross-sliding branch to 1 % (the bound the paper's comparisons are read at);
// the angular momentum about the contact point is conserved step by step with lever R (the
// torque is R times the friction force of the same step), so to rounding: 1e-9.
constexpr double kSlidingTol = 1e-2, kMomentumTol = 1e-9;

}  // namespace

TEST_CASE("Chung-Ooi 4: oblique impacts on a rigid plane over the angle range (both pass)") {
  // e = 0.98: the dashpot and the attraction are tiny, and hard materials overlap by 1e-3 R,
  // so the LIGGGHTS lever arm R - d/2 changes the spin by 1e-3 only: both pass the sliding
  // branch. Its angular momentum about the contact point drifts by O(d/R), the consistent one's not.
  for (const Material& m : {al_oxide, al_alloy}) {
    for (double deg = 5; deg < 90; deg += 10) {
      CAPTURE(deg);
      const double th = deg * pi / 180;
      Body a{0.0025, m, Vec3(3.9 * std::sin(th), 0, -3.9 * std::cos(th))};
      const Row r = both(a, nullptr, Material::rigid(), 0.092, 0.98);
      CHECK(r.lmom_con < kMomentumTol);
      CHECK(r.lmom_lig > 1e-6);
      if (r.psi >= kSlidingPsi) {
        CHECK(r.lig.dv < kSlidingTol);
        CHECK(r.lig.dw < kSlidingTol);
        CHECK(r.con.dv < kSlidingTol);
        CHECK(r.con.dw < kSlidingTol);
      }
    }
  }
}

TEST_CASE("Chung-Ooi 5: constant normal, varying tangential velocity; soft polyethylene needs lever R") {
  // e = 1, mu = 0.3, v_n = 5 m/s, on a plane of the sphere's own material. Polyethylene overlaps
  // by 3.5 % of R, so the torque arm R - d/2 of LIGGGHTS loses about 1 % of the spin change
  // (the overlap-weighted mean of d/2R): it misses the 1 % bound; with R the spin is exact.
  for (const Material* m : {&steel, &polyethylene}) {
    for (double vt : {0.1, 1.0, 5.0, 10.0, 15.0, 20.0, 30.0, 50.0, 70.0}) {
      CAPTURE(vt);
      Body a{1e-5, *m, Vec3(vt, 0, -5.0)};
      const Row r = both(a, nullptr, *m, 0.3, 1.0);
      CHECK(r.lmom_con < kMomentumTol);
      if (r.psi >= kSlidingPsi) {
        CHECK(r.con.dv < kSlidingTol);
        CHECK(r.con.dw < kSlidingTol);
        CHECK(r.lig.dv < kSlidingTol);  // the impulse is right, its arm is not
        if (m == &polyethylene) CHECK(r.lig.dw > kSlidingTol);
      }
    }
  }
}

TEST_CASE("Chung-Ooi 6: spinning sphere on a rigid plane at e = 0.5: LIGGGHTS misses the sliding branch") {
  // v_n = 0.2 m/s, spin w0 in [0.175, 21] rad/s, no tangential velocity. LIGGGHTS's friction
  // keeps acting with |F_n| while its F_n is attractive (min F_n ~ -0.1 F_max at e = 0.5):
  // the tangential impulse exceeds mu J_n.
  for (double w0 : {0.175, 0.5, 1.0, 2.0, 5.0, 10.0, 21.0}) {
    CAPTURE(w0);
    Body a{0.1, al_oxide, Vec3(0, 0, -0.2), Vec3(0, w0, 0)};
    const Row r = both(a, nullptr, Material::rigid(), 0.092, 0.5);
    CHECK(r.lmom_con < kMomentumTol);
    if (r.psi >= kSlidingPsi) {
      CHECK(r.con.dv < kSlidingTol);
      CHECK(r.con.dw < kSlidingTol);
      CHECK(r.lig.dv > kSlidingTol);
      CHECK(r.lig.dw > kSlidingTol);
    }
  }
}

namespace {
// Total angular momentum of a and b (about the origin) before and after, relative to the
// friction impulse's moment m* mu (1 + e) v_n R_a.
double total_momentum_error(const Body& a, const Body& b, double mu, double e, const Outcome& o) {
  auto l = [](const Body& q, const Vec3& x, const Vec3& v, const Vec3& w) {
    return Vec3(q.mass() * x.cross(v) + q.inertia() * w);
  };
  const Vec3 before = l(a, o.x0[0], a.v, a.w) + l(b, o.x0[1], b.v, b.w);
  const Vec3 after = l(a, o.x[0], o.v[0], o.w[0]) + l(b, o.x[1], o.v[1], o.w[1]);
  const double m_eff = a.mass() * b.mass() / (a.mass() + b.mass());
  return (after - before).norm() / (m_eff * mu * (1 + e) * std::abs(a.v[2] - b.v[2]) * a.radius);
}

// Returns how many of the spins put the impact in the gross-sliding branch (the closed form's).
int two_spheres(double ra, double rb) {
  int sliding = 0;
  // Both spin alike about y, so their contact points slip at (R_a + R_b) w0 against each other.
  for (double w0 : {0.175, 0.5, 1.0, 2.0, 5.0, 10.0, 21.0}) {
    CAPTURE(w0);
    Body a{ra, al_oxide, Vec3(0, 0, -0.1), Vec3(0, w0, 0)}, b{rb, al_oxide, Vec3(0, 0, 0.1), Vec3(0, w0, 0)};
    const Row r = both(a, &b, al_oxide, 0.092, 0.5);
    const double l_lig = total_momentum_error(a, b, 0.092, 0.5, impact<Liggghts>(a, &b, al_oxide, {0.5, 0.092, 0, 0}));
    const double l_con =
        total_momentum_error(a, b, 0.092, 0.5, impact<Consistent>(a, &b, al_oxide, {0.5, 0.092, 0, 0}));
    MESSAGE("total angular momentum: liggghts " << l_lig << ", consistent " << l_con);
    // The arms R - d/2 of the two grains add up to their distance, so LIGGGHTS conserves the
    // total angular momentum to rounding; the arms R exceed it by d, which costs O(d/R) of it.
    CHECK(l_lig < kMomentumTol);
    CHECK(l_con < 1e-3);
    if (r.psi >= kSlidingPsi) {
      CHECK(r.con.dv < kSlidingTol);
      CHECK(r.con.dw < kSlidingTol);
      CHECK(r.lig.dv > kSlidingTol);
      CHECK(r.lig.dw > kSlidingTol);
      ++sliding;
    }
  }
  return sliding;
}
}  // namespace

TEST_CASE("Chung-Ooi 7: two identical spinning spheres at e = 0.5: LIGGGHTS misses the sliding branch") {
  CHECK(two_spheres(0.1, 0.1) >= 3);  // the branch the test is about is reached
}

TEST_CASE("Chung-Ooi 8: two spinning spheres of different sizes at e = 0.5: LIGGGHTS misses the sliding branch") {
  CHECK(two_spheres(0.1, 0.05) >= 3);
}

TEST_CASE("a rigid wall and e = 0: what the materials accept") {
  // A rigid wall is Y = infinity, not a large number: Y* is the grain's own plane-strain modulus.
  const Material m{7.0e10, 0.3, 2699};
  CHECK(rel_err(y_eff(m, Material::rigid()), m.youngs_modulus / (1 - 0.3 * 0.3)) < 1e-15);
  CHECK(rel_err(g_eff(m, Material::rigid()), m.youngs_modulus / (2 * (2 - 0.3) * (1 + 0.3))) < 1e-15);
  CHECK_NOTHROW(MaterialTable({m, Material::rigid()}, std::vector<PairProps>(4)));
  // e = 0 is refused with the reason: no finite damping of these laws reaches it.
  try {
    MaterialTable(m, PairProps{0.0, 0.5, 0, 0});
    FAIL("e = 0 accepted");
  } catch (const ParameterError& err) {
    const std::string what = err.what();
    CHECK(what.find("restitution") != std::string::npos);
    CHECK(what.find("(0.05, 1]") != std::string::npos);
    CHECK(what.find("damping") != std::string::npos);
  }
  // The clamped law's restitution falls towards 0 only as the damping grows without bound.
  double previous = 1.0;
  for (double zeta : {0.5, 1.0, 2.0, 5.0, 10.0, 30.0}) {
    const double e = contact::clamped_hertz_restitution(zeta);
    CHECK(e > 0.0);
    CHECK(e < previous);
    previous = e;
  }
}

TEST_CASE("which LIGGGHTS choice costs what in the spinning impact (test 6, w0 = 5 rad/s, e = 0.5)") {
  // One change at a time from LIGGGHTS's composition, lever R - d/2 and total spring kept:
  //   clamp only (no attraction): the dashpot outside the cap in the stick branch remains; at
  //     first touch F_n is mostly damping, so the spring is under the cap while gamma_t v_tr
  //     exceeds it many times: about 12 % too much tangential impulse;
  //   cap only (friction of the capped spring-dashpot, none while F_n <= 0, with the attracting
  //     law): mu times the positive normal impulse exceeds mu J_n by the attraction's share, ~3 %;
  //   both: the closed form, whatever the lever and spring (hard grains: d/R ~ 1e-5).
  using namespace contact;
  using friction::SlidingCapped, friction::SlidingHistory, friction::TangentialSpring;
  using CappedLiggghtsGeometry = SlidingCapped<LeverArm::reduced, TangentialSpring::total>;
  using ClampOnly = Simulator<HertzClamped, SlidingHistory, boundary::PeriodicXY>;
  using CapOnly = Simulator<Hertz, CappedLiggghtsGeometry, boundary::PeriodicXY>;
  using Both = Simulator<HertzClamped, CappedLiggghtsGeometry, boundary::PeriodicXY>;
  const Body a{0.1, al_oxide, Vec3(0, 0, -0.2), Vec3(0, 5.0, 0)};
  const PairProps pp{0.5, 0.092, 0, 0};
  const SlidingError clamp_only = sliding_error(a, nullptr, 0.092, impact<ClampOnly>(a, nullptr, Material::rigid(), pp));
  const SlidingError cap_only = sliding_error(a, nullptr, 0.092, impact<CapOnly>(a, nullptr, Material::rigid(), pp));
  const SlidingError both_fixed = sliding_error(a, nullptr, 0.092, impact<Both>(a, nullptr, Material::rigid(), pp));
  MESSAGE("dv error: clamp only " << clamp_only.dv << ", cap only " << cap_only.dv << ", both " << both_fixed.dv);
  CHECK(clamp_only.dv > 0.08);
  CHECK(cap_only.dv > 0.02);
  CHECK(cap_only.dv < 0.05);
  CHECK(both_fixed.dv < 1e-4);
  CHECK(both_fixed.dw < 1e-4);
}
