#include "inputs.hpp"

#include <Eigen/Core>
#include <cmath>

#include "cli.hpp"
#include "envelope/core/mesh.hpp"
#include "formats/error.hpp"
#include "formats/io.hpp"
#include "placement.hpp"

namespace fg::verify_tool {
namespace {

void box(const std::vector<Eigen::Vector3d>& pts, Eigen::Vector3d& lo, Eigen::Vector3d& hi) {
  lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  for (const auto& p : pts) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
}

std::string box_text(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  auto v = [](const Eigen::Vector3d& x) {
    return "[" + format_double(x.x()) + ", " + format_double(x.y()) + ", " + format_double(x.z()) + "]";
  };
  return v(lo) + " .. " + v(hi);
}

void check_frames(const Inputs& in) {
  const std::optional<MeshSource> src = read_source_json(in.file.extra, in.env_name);
  if (src && src->sha256 && in.source.sha256) {
    if (*src->sha256 == *in.source.sha256 && !same_placement(src->placement, in.source.placement))
      throw InputError(
          in.env_name + ": different frames: the envelope was made from this mesh file (" + src->mesh +
          ", same sha256) placed with " + placement_text(src->placement) + ", but fg-verify places " +
          in.mesh_path + " with " + placement_text(in.source.placement) +
          " (give fg-verify the envelope's --scale/--transform, or move the envelope with fg-fit --place)");
    if (*src->sha256 != *in.source.sha256)
      cli::warn(in.env_name + ": the envelope was made from " + src->mesh + " placed with " +
                placement_text(src->placement) + ", not from " + in.mesh_path + " (placed here with " +
                placement_text(in.source.placement) + "): their frames are assumed to agree");
  }
  Eigen::Vector3d mlo, mhi, elo = Eigen::Vector3d::Constant(INFINITY), ehi = -elo;
  box(in.mesh.vertices, mlo, mhi);
  for (const SuperEllipsoid& s : in.envelope) {
    Eigen::Vector3d a, b;
    s.aabb(a, b);
    elo = elo.cwiseMin(a), ehi = ehi.cwiseMax(b);
  }
  const double off = (0.5 * (mlo + mhi) - 0.5 * (elo + ehi)).norm(), diag = (mhi - mlo).norm();
  const bool overlap = (elo.array() <= mhi.array()).all() && (mlo.array() <= ehi.array()).all();
  if (overlap && off > 0.5 * diag)  // boxes apart: verify_envelope's error says so
    cli::warn(
        in.env_name + ": mesh and envelope may be in different frames: the centres of their boxes are " +
        format_double(off) + " m apart (mesh " + in.mesh_path + " placed with " +
        placement_text(in.source.placement) + ": box " + box_text(mlo, mhi) + "; envelope box " +
        box_text(elo, ehi) +
        (src ? ", made from " + src->mesh + " placed with " + placement_text(src->placement) : "") + ")");
}

}  // namespace

Inputs read_inputs(const std::string& mesh_path, const std::string& env_path, const Placement& placement) {
  Inputs in;
  in.mesh_path = mesh_path;
  in.env_name = display_name(env_path);
  in.file = read_envelope(env_path);
  if (in.file.superellipsoids.empty()) throw InputError(in.env_name + ": superellipsoids: empty");
  in.envelope = superellipsoids_of(in.file);
  const std::string bytes = read_all(mesh_path);  // the digest; stdin is read once, here
  const bool stdio = mesh_path.empty() || mesh_path == "-";
  MeshLoadOptions load;
  const TriangleMesh file_mesh =
      stdio ? load_mesh_from_memory(bytes, display_name(mesh_path)) : load_mesh(mesh_path);
  in.precision = coordinate_precision(file_mesh, placement.scale);
  load.scale = placement.scale;
  load.transform = placement.transform;
  in.mesh = placement.is_identity() ? file_mesh
            : stdio                 ? load_mesh_from_memory(bytes, display_name(mesh_path), load)
                                    : load_mesh(mesh_path, load);
  in.source = cli::mesh_source(mesh_path, bytes, placement);
  check_frames(in);
  return in;
}

}  // namespace fg::verify_tool
