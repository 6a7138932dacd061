#include "envelope/verify/verify_envelope.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "formats/io.hpp"

namespace fg {
namespace {

std::string box_text(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  std::ostringstream s;
  s << "[" << format_double(lo.x()) << ", " << format_double(lo.y()) << ", " << format_double(lo.z()) << "] .. ["
    << format_double(hi.x()) << ", " << format_double(hi.y()) << ", " << format_double(hi.z()) << "]";
  return s.str();
}

constexpr double kUnitsRatio = 20.0;  // box diagonals this far apart are a units mistake

nlohmann::json vec(const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }

}  // namespace

VerifyResult verify_envelope(const TriangleMesh& mesh, const std::vector<SuperEllipsoid>& envelope,
                             const VerifyOptions& opt) {
  if (envelope.empty()) throw std::invalid_argument("envelope has no super-ellipsoids");
  if (mesh.triangles.empty()) throw std::invalid_argument("mesh has no triangles");
  for (std::size_t j = 0; j < envelope.size(); ++j) {
    try {
      envelope[j].validate();
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("superellipsoids[" + std::to_string(j) + "]: " + e.what());
    }
  }
  Eigen::Vector3d mlo = Eigen::Vector3d::Constant(INFINITY), mhi = -mlo, elo = mlo, ehi = mhi;
  for (const auto& v : mesh.vertices) {
    mlo = mlo.cwiseMin(v);
    mhi = mhi.cwiseMax(v);
  }
  bool overlaps = false;
  for (const auto& s : envelope) {
    Eigen::Vector3d a, b;
    s.aabb(a, b);
    elo = elo.cwiseMin(a);
    ehi = ehi.cwiseMax(b);
    if ((a.array() <= mhi.array()).all() && (mlo.array() <= b.array()).all()) overlaps = true;
  }
  if (!overlaps)
    throw std::invalid_argument("envelope does not overlap the mesh: they are in different frames (placement or units) "
                                "(mesh box " + box_text(mlo, mhi) + ", envelope box " + box_text(elo, ehi) + ")");
  // A millimetre mesh around a metre envelope overlaps it but is 1000 times larger.
  const double ratio = (mhi - mlo).norm() / (ehi - elo).norm();
  if (!(ratio < kUnitsRatio && ratio > 1.0 / kUnitsRatio))
    throw std::invalid_argument("envelope and mesh sizes differ by a factor " + format_double(ratio) +
                                ": different units or frames? (mesh box " + box_text(mlo, mhi) + ", envelope box " +
                                box_text(elo, ehi) + ")");

  VerifyResult r;
  r.vertices = mesh.vertices.size();
  r.triangles = mesh.triangles.size();
  r.topology = mesh_topology(mesh);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    r.mesh_area += 0.5 * (mesh.vertices[std::size_t(tri[1])] - mesh.vertices[std::size_t(tri[0])])
                             .cross(mesh.vertices[std::size_t(tri[2])] - mesh.vertices[std::size_t(tri[0])])
                             .norm();
  }
  if (r.topology.closed()) r.blade_volume = std::abs(signed_volume(mesh));
  r.superellipsoids = envelope.size();
  for (const auto& s : envelope) r.total_volume += s.volume();
  if (opt.compute_volume) {
    r.union_volume = union_volume(envelope, opt.volume);
    r.overlap = r.total_volume - r.union_volume->volume;
    if (r.blade_volume && r.union_volume->volume > 0) r.tightness = *r.blade_volume / r.union_volume->volume;
  }
  r.coverage = verify_coverage(mesh, envelope, opt.coverage);
  r.free_space = measure_free_space(mesh, envelope, opt.free_space);
  return r;
}

nlohmann::json verify_report_json(const VerifyResult& r) {
  using nlohmann::json;
  json j = json::object();
  j["format"] = "fghocbf.verify";
  j["version"] = 1;
  j["mesh"] = {{"vertices", r.vertices},
               {"triangles", r.triangles},
               {"components", r.free_space.blades},
               {"closed", r.topology.closed()},
               {"oriented", r.topology.oriented()},
               {"boundary_edges", r.topology.boundary_edges},
               {"nonmanifold_edges", r.topology.nonmanifold_edges},
               {"area", r.mesh_area}};
  const auto& c = r.coverage;
  json regions = json::array();
  for (const auto& g : c.regions)
    regions.push_back({{"triangles", g.triangles},
                       {"triangle_count", g.triangle_count},
                       {"centroid", vec(g.centroid)},
                       {"area_outside", g.area_outside},
                       {"max_outside", g.max_outside},
                       {"worst_point", vec(g.worst_point)}});
  j["coverage"] = {{"complete", c.complete},
                   {"covered_fraction", c.covered_fraction},
                   {"certified_fraction", c.certified_fraction},
                   {"triangles", c.triangles},
                   {"certified_triangles", c.certified_triangles},
                   {"sampled_triangles", c.sampled_triangles},
                   {"uncovered_triangles", c.uncovered_triangles},
                   {"samples", c.samples},
                   {"samples_outside", c.samples_outside},
                   {"edge_gaps", c.edge_gaps},
                   {"tolerance", c.tolerance},
                   {"within_tolerance", c.within_tolerance},
                   {"worst_outside", c.worst_outside},
                   {"region_count", c.region_count},
                   {"regions", regions}};
  if (!c.complete) {
    j["coverage"]["worst_point"] = vec(c.worst_point);
    j["coverage"]["worst_superellipsoid"] = c.worst_superellipsoid;
  }
  json vol = {{"superellipsoids", r.superellipsoids}, {"total_volume", r.total_volume}};
  if (r.union_volume) {
    vol["union_volume"] = r.union_volume->volume;
    vol["union_volume_error_bound"] = r.union_volume->error_bound;
    vol["union_volume_estimates"] = r.union_volume->estimates;
    vol["union_volume_cell"] = r.union_volume->cell_size;
    vol["union_volume_rays"] = r.union_volume->rays;
    vol["overlap"] = r.overlap;
  }
  if (r.blade_volume) {
    vol["blade_volume"] = *r.blade_volume;
    if (r.tightness) vol["tightness"] = *r.tightness;
  } else {
    vol["blade_volume"] = "open mesh";
  }
  j["volume"] = vol;
  const auto& f = r.free_space;
  json passages = json::array();
  for (const auto& p : f.passages)
    passages.push_back({{"blades", {p.blade_a, p.blade_b}},
                        {"rays", p.rays},
                        {"true_gap", {{"min", p.true_min}, {"median", p.true_median}}},
                        {"free_gap", {{"min", p.free_min}, {"p5", p.free_p5}, {"median", p.free_median}}},
                        {"free_ratio", {{"min", p.ratio_min}, {"p5", p.ratio_p5}, {"median", p.ratio_median}}},
                        {"free_min_ray", {vec(p.free_min_from), vec(p.free_min_to)}},
                        {"narrowest", {{"points", {vec(p.narrowest_a), vec(p.narrowest_b)}},
                                       {"width", p.narrowest_width},
                                       {"envelope_gap", p.narrowest_envelope_gap}}}});
  json clear = json::array();
  for (const auto& b : f.clearances)
    clear.push_back({{"blades", {b.blade_a, b.blade_b}},
                     {"superellipsoids", {b.superellipsoid_a, b.superellipsoid_b}},
                     {"distance", b.distance},
                     {"intersecting", b.intersecting}});
  j["free_space"] = {{"blades", f.blades},
                     {"superellipsoid_blade", f.superellipsoid_blade},
                     {"passages", passages},
                     {"clearances", clear}};
  j["free_space"]["min_clearance"] = f.has_clearance ? json(f.min_clearance) : json(nullptr);
  return j;
}

}  // namespace fg
