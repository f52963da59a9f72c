#pragma once
// LAMMPS text dump ("dump custom") writer: OVITO opens it directly (ParaView: io/vtu.hpp);
// the `radius` column gives OVITO the sphere sizes. Grains are written in id order with
// unwrapped coordinates xu/yu beside the wrapped x/y, so MSD tools can use either.
#include <cmath>
#include <cstdio>
#include <ostream>
#include <string>

#include "rheodem/boundary/concepts.hpp"
#include "rheodem/particles/particle_store.hpp"

namespace rheodem::io {

// Writes one frame. `index_of(id)` maps ids to store indices; `zlo/zhi` bound the open z axis.
template <class IndexOf>
void write_lammps_dump_frame(std::ostream& os, const ParticleStore& s, const boundary::Box& box, real zlo, real zhi,
                             long timestep, real time, IndexOf&& index_of) {
  // ITEM: TIME as LAMMPS writes it with dump_modify time yes (OVITO reads it); NaN: none
  if (std::isfinite(time)) {
    char t[64];
    std::snprintf(t, sizeof t, "ITEM: TIME\n%.17g\n", time);
    os << t;
  }
  os << "ITEM: TIMESTEP\n" << timestep << "\nITEM: NUMBER OF ATOMS\n" << s.size() << "\n";
  os << "ITEM: BOX BOUNDS pp pp " << (box.periodic[2] ? "pp" : "ff") << "\n";
  char buf[512];
  std::snprintf(buf, sizeof buf, "%.10g %.10g\n%.10g %.10g\n%.10g %.10g\n", box.lo[0], box.hi[0], box.lo[1], box.hi[1],
                zlo, zhi);
  os << buf;
  os << "ITEM: ATOMS id type mobile radius x y z xu yu zu vx vy vz omegax omegay omegaz fx fy fz\n";
  const Vec3 len = box.length();
  for (std::uint32_t id = 0; id < s.size(); ++id) {
    const std::size_t i = index_of(id);
    const Vec3& x = s.x[i];
    const Vec3 xu = x + Vec3(s.image[i][0] * len[0], s.image[i][1] * len[1], 0.0);
    std::snprintf(buf, sizeof buf,
                  "%u %u %d %.9g %.12g %.12g %.12g %.12g %.12g %.12g %.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g\n",
                  id + 1, s.type[i] + 1, s.is_frozen(i) ? 0 : 1, s.radius[i], x[0], x[1], x[2], xu[0], xu[1], xu[2],
                  s.v[i][0], s.v[i][1], s.v[i][2], s.omega[i][0], s.omega[i][1], s.omega[i][2], s.force[i][0],
                  s.force[i][1], s.force[i][2]);
    os << buf;
  }
}

}  // namespace rheodem::io
