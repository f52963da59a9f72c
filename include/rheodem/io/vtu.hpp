#pragma once
// ParaView output: one VTK XML UnstructuredGrid file (.vtu) per frame, the grains as vertex
// cells with their data as point arrays, and a .pvd collection that lists the frames with their
// times (File > Open the .pvd in ParaView; a Glyph filter with "radius" as scale array draws the
// spheres). Written directly, in ASCII with 17 significant digits: the format is a few tags
// around the arrays, and VTK's own library (libvtk9-dev) would be a large dependency for that.
#include <cstdint>
#include <filesystem>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "rheodem/io/atomic_file.hpp"
#include "rheodem/particles/particle_store.hpp"

namespace rheodem::io {

// One frame: every grain, in the store's order, with id, radius, velocity, spin, a glued flag
// (frozen grains) and its contact count (contacts[i] for store index i; empty: not written).
inline std::string vtu_frame(const ParticleStore& s, double time, std::uint64_t step,
                             const std::vector<std::int32_t>& contacts = {}) {
  const std::size_t n = s.size();
  std::ostringstream o;
  o.precision(17);
  o << "<?xml version=\"1.0\"?>\n"
    << "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
    << "<UnstructuredGrid>\n<FieldData>\n"
    << "<DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">" << time << "</DataArray>\n"
    << "<DataArray type=\"Int64\" Name=\"Step\" NumberOfTuples=\"1\" format=\"ascii\">" << step << "</DataArray>\n"
    << "</FieldData>\n<Piece NumberOfPoints=\"" << n << "\" NumberOfCells=\"" << n << "\">\n";
  auto vec3 = [&](const char* name, const std::vector<Vec3>& v) {
    o << "<DataArray type=\"Float64\" Name=\"" << name << "\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (const Vec3& a : v) o << a[0] << ' ' << a[1] << ' ' << a[2] << '\n';
    o << "</DataArray>\n";
  };
  o << "<Points>\n";
  vec3("Points", s.x);
  o << "</Points>\n<PointData Scalars=\"radius\" Vectors=\"velocity\">\n";
  o << "<DataArray type=\"Int64\" Name=\"id\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) o << s.id[i] << '\n';
  o << "</DataArray>\n<DataArray type=\"Float64\" Name=\"radius\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) o << s.radius[i] << '\n';
  o << "</DataArray>\n";
  vec3("velocity", s.v);
  vec3("spin", s.omega);
  o << "<DataArray type=\"Int32\" Name=\"glued\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) o << (i >= s.n_mobile() ? 1 : 0) << '\n';
  o << "</DataArray>\n";
  if (contacts.size() == n) {
    o << "<DataArray type=\"Int32\" Name=\"contacts\" format=\"ascii\">\n";
    for (std::int32_t c : contacts) o << c << '\n';
    o << "</DataArray>\n";
  }
  o << "</PointData>\n<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) o << i << '\n';
  o << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) o << i + 1 << '\n';
  o << "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";  // 1: VTK_VERTEX
  for (std::size_t i = 0; i < n; ++i) o << "1\n";
  o << "</DataArray>\n</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
  return o.str();
}

// The collection of frames: (time, file name relative to the .pvd) in time order.
inline std::string pvd_collection(const std::vector<std::pair<double, std::string>>& frames) {
  std::ostringstream o;
  o.precision(17);
  o << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
    << "<Collection>\n";
  for (const auto& [t, file] : frames) o << "<DataSet timestep=\"" << t << "\" part=\"0\" file=\"" << file << "\"/>\n";
  o << "</Collection>\n</VTKFile>\n";
  return o.str();
}

// Contacts per grain (store index) from the simulator's records of one force computation.
template <class Records>
std::vector<std::int32_t> contact_counts(std::size_t n, const Records& contacts) {
  std::vector<std::int32_t> c(n, 0);
  for (const auto& r : contacts) {
    if (r.i < n) ++c[r.i];
    if (r.j < n) ++c[r.j];  // (j = UINT32_MAX for a wall contact)
  }
  return c;
}

}  // namespace rheodem::io
