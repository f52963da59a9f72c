#pragma once
// What a simulator's checkpoint holds (Simulator::write_state and read_state, defined here;
// sim/simulator.hpp includes this file after the class), and the checks a restored state passes
// before it is used: a checkpoint is untrusted input, so a corrupted or edited file gives a
// CheckpointError naming the problem, never undefined behaviour later.
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "rheodem/boundary/concepts.hpp"
#include "rheodem/io/checkpoint.hpp"
#include "rheodem/neighbor/verlet_list.hpp"
#include "rheodem/particles/particle_store.hpp"

#include "rheodem/sim/simulator.hpp"  // (which includes this file after the class)

namespace rheodem::state {

// The grains in their storage order: counts, then every field of the store.
inline void write_grains(io::ByteWriter& w, const ParticleStore& s) {
  w.put<std::uint64_t>(s.size());
  w.put<std::uint64_t>(s.n_mobile());
  s.for_each_field([&](const char*, const auto& f) { w.put_vector(f); });
}
// Reads what write_grains wrote into a store of as many grains (ParticleStore::placeholder).
inline void read_grains(io::ByteReader& r, ParticleStore& s) {
  const auto n = r.get<std::uint64_t>();
  const auto nm = r.get<std::uint64_t>();
  if (n != s.size() || nm != s.n_mobile())
    throw io::CheckpointError("checkpoint holds " + std::to_string(n) + " grains (" + std::to_string(nm) +
                              " mobile), this simulator " + std::to_string(s.size()) + " (" + std::to_string(s.n_mobile()) + ")");
  s.for_each_field([&](const char* name, auto& f) {
    auto v = r.get_vector<typename std::decay_t<decltype(f)>::value_type>(n);
    if (v.size() != n) throw io::CheckpointError(std::string("checkpoint field ") + name + " has the wrong size");
    f = std::move(v);
  });
}

// The list's rows, partners and histories (the derived owners and images are recomputed).
template <std::size_t H>
void write_list(io::ByteWriter& w, const neighbor::VerletList<H>& list) {
  w.put_vector(list.offset);
  w.put_vector(list.partner);
  w.put_vector(list.hist);
}
template <std::size_t H>
void read_list(io::ByteReader& r, neighbor::VerletList<H>& list, std::size_t n) {
  list.offset = r.get_vector<std::uint32_t>(n + 1);
  if (list.offset.size() != n + 1) throw io::CheckpointError("checkpoint field neighbour offsets has the wrong size");
  list.partner = r.get_vector<std::uint32_t>();
  list.hist = r.get_vector<real>();
  if (list.hist.size() != list.partner.size() * H) throw io::CheckpointError("checkpoint field contact history has the wrong size");
}

// Finite state, positive radii and masses, grains at most one box length outside the periodic
// box, material types in range; x_ref: the reference positions of the rebuild check.
inline void check_grains(const ParticleStore& p, const std::vector<Vec3>& x_ref, const boundary::Box& box, std::size_t ntypes) {
  auto finite = [](const Vec3& a) { return std::isfinite(a[0]) && std::isfinite(a[1]) && std::isfinite(a[2]); };
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!finite(p.x[i]) || !finite(p.v[i]) || !finite(p.omega[i]) || !finite(p.force[i]) || !finite(p.torque[i]) || !finite(x_ref[i]))
      throw io::CheckpointError("checkpoint: non-finite grain state");
    if (!(p.radius[i] > 0) || !(p.mass[i] > 0) || !(p.inv_mass[i] > 0) || !(p.inv_inertia[i] > 0) ||
        !std::isfinite(p.inv_mass[i]) || !std::isfinite(p.inv_inertia[i]) || !std::isfinite(p.radius[i]))
      throw io::CheckpointError("checkpoint: invalid grain radius or mass");
    for (int k = 0; k < 3; ++k)
      if (box.periodic[k] && (p.x[i][k] < box.lo[k] - box.length()[k] || p.x[i][k] > box.hi[k] + box.length()[k]))
        throw io::CheckpointError("checkpoint: grain outside the periodic box");
  }
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.type[i] >= ntypes) throw io::CheckpointError("checkpoint: grain type out of range");
}

// Rows that are monotonic and end at the partner count, partners that are grains, and an id
// table that finds every grain.
template <std::size_t H>
void check_list(const neighbor::VerletList<H>& list, const ParticleStore& p, const std::vector<std::uint32_t>& index_of_id) {
  const std::size_t n = p.size();
  for (std::size_t i = 0; i < n; ++i)
    if (list.offset[i] > list.offset[i + 1]) throw io::CheckpointError("checkpoint: neighbour offsets not monotonic");
  if (list.offset[0] != 0 || list.offset[n] != list.partner.size())
    throw io::CheckpointError("checkpoint: neighbour offsets inconsistent with the partner list");
  for (auto j : list.partner)
    if (j >= n) throw io::CheckpointError("checkpoint: neighbour index out of range");
  for (auto id : p.id)
    if (id >= index_of_id.size() || index_of_id[id] >= n) throw io::CheckpointError("checkpoint: id table inconsistent");
}

}  // namespace rheodem::state

namespace rheodem {

template <contact::ContactLaw Law, contact::FrictionModel Friction, boundary::Boundary Bnd, integrate::Integrator Integ>
void Simulator<Law, Friction, Bnd, Integ>::write_state(io::ByteWriter& w) const {
  if (!set_up_) throw std::logic_error("Simulator::write_state before setup(): call setup() or step() first");
  state::write_grains(w, s_);
  state::write_list(w, list_);
  w.put_vector(check_.reference()); w.put_vector(walls_.history()); w.put_vector(index_of_id_);
  w.put(time_); w.put(steps_); w.put(rebuilds_);
  w.put<std::uint8_t>(set_up_); w.put<std::uint8_t>(force_rebuild_);
  w.put(boundary_.gravity());
}

// Reads into a copy and checks every value and index before anything derived is computed from
// them: a refused file leaves this simulator as it was, and a corrupted one cannot reach
// undefined behaviour (a NaN cast to an index, an index out of bounds).
template <contact::ContactLaw Law, contact::FrictionModel Friction, boundary::Boundary Bnd, integrate::Integrator Integ>
void Simulator<Law, Friction, Bnd, Integ>::read_state(io::ByteReader& r) {
  Simulator next(*this);
  state::read_grains(r, next.s_);
  const std::size_t n = next.s_.size(), nm = next.s_.n_mobile();
  state::read_list(r, next.list_, n);
  next.check_.reference() = r.get_vector<Vec3>(n);
  if (next.check_.reference().size() != n) throw io::CheckpointError("checkpoint field reference positions has the wrong size");
  next.walls_.history() = r.get_vector<real>();
  next.index_of_id_ = r.get_vector<std::uint32_t>();
  next.time_ = r.get<real>(); next.steps_ = r.get<std::uint64_t>(); next.rebuilds_ = r.get<std::uint64_t>();
  next.set_up_ = r.get<std::uint8_t>() != 0; next.force_rebuild_ = r.get<std::uint8_t>() != 0;
  try {
    next.boundary_.set_gravity(r.get<Vec3>());
  } catch (const ParameterError&) {
    throw io::CheckpointError("checkpoint: non-finite gravity");
  }
  state::check_grains(next.s_, next.check_.reference(), next.boundary_.domain(), materials_.ntypes());
  if (!std::isfinite(next.time_)) throw io::CheckpointError("checkpoint: non-finite time");
  state::check_list(next.list_, next.s_, next.index_of_id_);
  if constexpr (boundary::HasWalls<Bnd>)
    if (!next.walls_.history().empty() && next.walls_.history().size() != nm * next.boundary_.walls().size() * H)
      throw io::CheckpointError("checkpoint: wall history has the wrong size");
  try {
    next.list_.find_images(next.s_, next.boundary_);  // derived: the images the pairs use now
  } catch (const ParameterError&) {
    throw io::CheckpointError("checkpoint: a listed pair spans more than one box length");
  }
  // derived from what was just read and checked
  next.check_.reset_nodes(next.range());  // from the reference positions
  next.pairs_.find_uniform(next.s_);      // from the radii and masses
  next.walls_.invalidate();
  next.split_.invalidate();
  ++next.pair_epoch_;
  *this = std::move(next);
}

}  // namespace rheodem
