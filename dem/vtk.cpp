#include "dem/vtk.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace rdea::dem {

namespace {

// Writes through a temporary file renamed into place, so a reader never sees half a file.
template <class Body>
void write_atomically(const std::string& path, Body&& body) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) throw std::runtime_error("cannot write " + tmp);
    out.precision(10);
    body(out);
    if (!out) throw std::runtime_error("writing " + tmp + " failed (disk full?)");
  }
  std::filesystem::rename(tmp, path);
}

void points(std::ofstream& out, const Particles& p) {
  out << "<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (const Vec3& x : p.x) out << x.x() << ' ' << x.y() << ' ' << x.z() << '\n';
  out << "</DataArray></Points>\n";
}

void array(std::ofstream& out, const std::string& name, const std::vector<double>& values) {
  out << "<DataArray type=\"Float64\" Name=\"" << name << "\" format=\"ascii\">\n";
  for (double v : values) out << v << '\n';
  out << "</DataArray>\n";
}

}  // namespace

void write_particles_vtu(const std::string& path, const Particles& p,
                         const std::vector<std::pair<std::string, std::vector<double>>>& arrays) {
  const std::size_t n = p.size();
  for (const auto& [name, values] : arrays) {
    if (values.size() != n) throw std::invalid_argument("VTK array '" + name + "' has the wrong length");
  }
  write_atomically(path, [&](std::ofstream& out) {
    out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
        << "<UnstructuredGrid><Piece NumberOfPoints=\"" << n << "\" NumberOfCells=\"" << n << "\">\n";
    points(out, p);
    out << "<Cells><DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i) out << i << '\n';
    out << "</DataArray><DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i) out << i + 1 << '\n';
    out << "</DataArray><DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i) out << "1\n";  // VTK_VERTEX
    out << "</DataArray></Cells>\n<PointData Scalars=\"radius\">\n";
    array(out, "radius", p.radius);
    array(out, "alpha", p.alpha);
    for (const auto& [name, values] : arrays) array(out, name, values);
    out << "</PointData>\n</Piece></UnstructuredGrid></VTKFile>\n";
  });
}

void write_bonds_vtu(const std::string& path, const Particles& p, const BondSet& bonds, bool broken_only) {
  std::vector<std::size_t> kept;
  for (std::size_t k = 0; k < bonds.size(); ++k) {
    if (!broken_only || bonds.broken[k] != 0U) kept.push_back(k);
  }
  write_atomically(path, [&](std::ofstream& out) {
    out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
        << "<UnstructuredGrid><Piece NumberOfPoints=\"" << p.size() << "\" NumberOfCells=\"" << kept.size() << "\">\n";
    points(out, p);
    out << "<Cells><DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
    for (std::size_t k : kept) out << bonds.constants[k].i << ' ' << bonds.constants[k].j << '\n';
    out << "</DataArray><DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
    for (std::size_t c = 0; c < kept.size(); ++c) out << 2 * (c + 1) << '\n';
    out << "</DataArray><DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
    for (std::size_t c = 0; c < kept.size(); ++c) out << "3\n";  // VTK_LINE
    out << "</DataArray></Cells>\n<CellData>\n<DataArray type=\"Float64\" Name=\"broken\" format=\"ascii\">\n";
    for (std::size_t k : kept) out << (bonds.broken[k] != 0U ? 1 : 0) << '\n';
    out << "</DataArray>\n</CellData>\n</Piece></UnstructuredGrid></VTKFile>\n";
  });
}

}  // namespace rdea::dem
