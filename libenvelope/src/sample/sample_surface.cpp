#include "envelope/sample/sample_surface.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <sstream>
#include <string>

#include "formats/error.hpp"
#include "formats/io.hpp"
#include "formats/ply_metadata.hpp"

namespace fg {

bool is_point_cloud_ply(const std::string& bytes) {
  if (bytes.compare(0, 3, "ply") != 0) return false;
  const std::size_t end = bytes.find("end_header");
  if (end == std::string::npos) return false;  // let the mesh reader report it
  std::istringstream header(bytes.substr(0, end));
  std::string line;
  while (std::getline(header, line)) {
    std::istringstream ls(line);
    std::string kw, name;
    long long count = 0;
    if (ls >> kw >> name >> count && kw == "element" && name == "face" && count > 0) return false;
  }
  return true;
}

namespace {

void check_load(const MeshLoadOptions& load, const std::string& name) {
  if (!std::isfinite(load.scale) || load.scale <= 0.0)
    throw InputError(name + ": scale: must be a positive finite number, got " + format_double(load.scale));
  if (!load.transform.allFinite()) throw InputError(name + ": transform: non-finite entry");
}

SurfaceSampleResult from_cloud(const std::string& bytes, const std::string& name,
                               const SurfaceSampleOptions& opt) {
  std::istringstream in(bytes);
  PlyReadOptions ro;
  ro.require_normals = false;
  PointCloud src = read_ply(in, name, ro);
  if (src.size() < 3) throw InputError(name + ": vertex: a point cloud needs at least 3 points, got " + std::to_string(src.size()));
  SurfaceSampleResult res;
  res.from_point_cloud = true;
  const Eigen::Matrix3d rot = opt.load.transform.topLeftCorner<3, 3>();
  const Eigen::Vector3d shift = opt.load.transform.topRightCorner<3, 1>();
  PointCloud& out = res.cloud;
  out.points.reserve(src.size());
  for (const auto& p : src.points) out.points.push_back(rot * (opt.load.scale * p) + shift);
  if (src.has_normals()) {
    for (const auto& n : src.normals) out.normals.push_back((rot * n).normalized());
    append_metadata(out.comments, {.sampler = "given-normals", .sampler_seed = opt.sample.seed});
  } else {
    try {
      out.normals = estimate_normals(out.points, opt.normals).normals;
    } catch (const std::invalid_argument& e) {
      throw InputError(name + ": " + std::string(e.what()).substr(std::string("estimate_normals: ").size()));
    }
    append_metadata(out.comments, {.sampler = "estimated-normals", .sampler_seed = opt.sample.seed, .knn = opt.normals.knn});
  }
  if (src.has_labels()) out.labels = src.labels;
  return res;
}

// The mesh cloud of a loaded mesh as a sample result, with mesh_cloud_from_file's warning.
SurfaceSampleResult mesh_cloud_result(const TriangleMesh& mesh, const std::string& name, const MeshCloudOptions& mo) {
  MeshCloudResult mc;
  try {
    mc = mesh_cloud(mesh, mo);
  } catch (const std::invalid_argument& e) {
    throw InputError(name + ": " + std::string(e.what()).substr(std::string("mesh_cloud: ").size()));
  }
  SurfaceSampleResult res;
  res.cloud = std::move(mc.cloud);
  res.mesh_cloud = true;
  res.input_triangles = mc.input_triangles;
  res.topology = mc.topology;
  res.triangles_flipped = mc.triangles_flipped;
  if (!mc.topology.closed()) res.warnings.push_back(open_mesh_warning(name, mc.topology));
  const auto head = write_metadata({.input_triangles = res.input_triangles});
  res.cloud.comments.insert(res.cloud.comments.begin(), head.begin(), head.end());
  return res;
}

}  // namespace

std::string open_mesh_warning(const std::string& name, const MeshTopology& t) {
  return name + ": mesh is open (" + std::to_string(t.boundary_edges) + " boundary, " +
         std::to_string(t.nonmanifold_edges) + " non-manifold edges): normals follow the file's winding" +
         (t.inconsistent_edges > 0 ? ", which is inconsistent on " + std::to_string(t.inconsistent_edges) + " edges"
                                   : "");
}

SurfaceSampleResult sample_surface(const std::string& path, const SurfaceSampleOptions& opt) {
  const std::string name = display_name(path);
  check_load(opt.load, name);
  const std::string bytes = read_all(path);
  if (bytes.empty()) throw InputError(name + ": empty file");
  SurfaceSampleResult res;
  if (is_point_cloud_ply(bytes)) {
    res = from_cloud(bytes, name, opt);
  } else {
    const bool stdio = path.empty() || path == "-";
    const TriangleMesh mesh = stdio ? load_mesh_from_memory(bytes, name, opt.load) : load_mesh(path, opt.load);
    if (opt.mesh_cloud) return mesh_cloud_result(mesh, name, opt.mesh);
    SampleResult s = sample_mesh(mesh, opt.sample);
    res.cloud = std::move(s.cloud);
    res.input_triangles = mesh.num_triangles();
    res.cover_radius = s.cover_radius;
    res.topology = s.topology;
    res.triangles_flipped = s.triangles_flipped;
    const MeshTopology& t = s.topology;
    if (!t.closed() && t.inconsistent_edges > 0)
      res.warnings.push_back(name + ": mesh is open (" + std::to_string(t.boundary_edges) +
                             " boundary, " + std::to_string(t.nonmanifold_edges) +
                             " non-manifold edges) and its winding is inconsistent on " +
                             std::to_string(t.inconsistent_edges) +
                             " edges: normals follow the file's winding");
    else if (!t.closed())
      res.warnings.push_back(name + ": mesh is open (" + std::to_string(t.boundary_edges) +
                             " boundary, " + std::to_string(t.nonmanifold_edges) +
                             " non-manifold edges): normals follow the file's winding");
  }
  const auto head = write_metadata({.input_triangles = res.input_triangles});
  res.cloud.comments.insert(res.cloud.comments.begin(), head.begin(), head.end());
  return res;
}

}  // namespace fg
