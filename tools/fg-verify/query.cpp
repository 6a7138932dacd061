#include "query.hpp"

#include <sstream>

#include "cli.hpp"
#include "envelope/verify/distance_query.hpp"
#include "envelope/verify/passages.hpp"
#include "formats/error.hpp"
#include "formats/io.hpp"

namespace fg::verify_tool {
namespace {

using nlohmann::json;

json vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

std::vector<double> numbers(const std::string& flag, const std::string& text, std::size_t count) {
  std::vector<double> v;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    const std::optional<double> x = parse_double(item);
    if (!x || !std::isfinite(*x))
      throw InputError(flag + ": not a finite number '" + printable(item, 40) + "' in '" +
                       printable(text, 80) + "'");
    v.push_back(*x);
  }
  if (v.size() != count)
    throw InputError(flag + ": expected " + std::to_string(count) + " comma-separated numbers, got " +
                     std::to_string(v.size()) + " in '" + printable(text, 80) + "'");
  return v;
}

json distances(const Inputs& in, const Eigen::Vector3d& p0, const Eigen::Vector3d& p1) {
  const DistanceQueryResult r = query_distances(in.mesh, in.envelope, p0, p1);
  json per = json::array();
  for (const SuperellipsoidDistance& d : r.superellipsoids)
    per.push_back({{"superellipsoid", d.superellipsoid},
                   {"inside", d.inside},
                   {"distance", d.distance},
                   {"lower_bound", d.lower_bound},
                   {"converged", d.converged},
                   {"on_query", vec(d.on_query)},
                   {"on_envelope", vec(d.on_envelope)}});
  const SuperellipsoidDistance& n = r.superellipsoids[r.nearest];
  return {{"mesh",
           {{"distance", r.mesh.distance},
            {"on_query", vec(r.mesh.on_query)},
            {"on_mesh", vec(r.mesh.on_mesh)},
            {"triangle", r.mesh.triangle},
            {"blade", r.mesh_blade}}},
          {"envelope",
           {{"distance", n.distance},
            {"lower_bound", n.lower_bound},
            {"inside", n.inside},
            {"superellipsoid", r.nearest},
            {"on_query", vec(n.on_query)},
            {"on_envelope", vec(n.on_envelope)},
            {"superellipsoids", per}}}};
}

}  // namespace

void add_query_flags(CLI::App& app, QueryFlags& q) {
  q.command =
      app.add_subcommand("query",
                         "Distances (m) from --point/--segment to the mesh and to each super-ellipsoid, "
                         "and every passage between neighbouring blades with its centreline");
  q.command->fallthrough();
  q.command->add_option("--point", q.points, "A point x,y,z (m, world frame); repeat for more");
  q.command->add_option("--segment", q.segments,
                        "A segment x1,y1,z1,x2,y2,z2 (an endoscope shaft); repeat for more");
  q.command->add_option("--stations", q.stations, "Centreline stations per passage (0: none)")
      ->capture_default_str()
      ->check(cli::in_range(0, 10000));
  q.command
      ->add_option("--axis", q.axis, "Centreline direction x,y,z (default: the blades' principal direction)")
      ->expected(3)
      ->delimiter(',');
}

void check_query_flags(const QueryFlags& q) {
  for (const std::string& s : q.points) numbers("--point", s, 3);
  for (const std::string& s : q.segments) numbers("--segment", s, 6);
  if (!q.axis.empty() && !(Eigen::Vector3d(q.axis[0], q.axis[1], q.axis[2]).norm() > 0))
    throw InputError("--axis: must be a finite non-zero vector");
}

nlohmann::json run_query(const Inputs& in, const QueryFlags& q) {
  PassageOptions po;
  po.centreline_stations = q.stations;
  if (!q.axis.empty()) {
    po.axis = Eigen::Vector3d(q.axis[0], q.axis[1], q.axis[2]);
    if (!po.axis.allFinite() || !(po.axis.norm() > 0))
      throw InputError("--axis: must be a finite non-zero vector");
  }
  json queries = json::array();
  for (const std::string& s : q.points) {
    const std::vector<double> v = numbers("--point", s, 3);
    const Eigen::Vector3d p(v[0], v[1], v[2]);
    json j = distances(in, p, p);
    j["point"] = vec(p);
    queries.push_back(j);
  }
  for (const std::string& s : q.segments) {
    const std::vector<double> v = numbers("--segment", s, 6);
    const Eigen::Vector3d a(v[0], v[1], v[2]), b(v[3], v[4], v[5]);
    json j = distances(in, a, b);
    j["segment"] = {vec(a), vec(b)};
    queries.push_back(j);
  }
  const PassagesResult pr = measure_passages(in.mesh, in.envelope, po);
  json passages = json::array();
  for (const Passage& p : pr.passages) {
    json line = json::array();
    for (const CentrelinePoint& c : p.centreline)
      line.push_back({{"point", vec(c.point)},
                      {"width", c.width},
                      {"clearance", c.clearance},
                      {"envelope_width", c.envelope_width},
                      {"envelope_clearance", c.envelope_clearance},
                      {"on_blades", {vec(c.on_a), vec(c.on_b)}}});
    passages.push_back({{"blades", {p.blade_a, p.blade_b}},
                        {"narrowest",
                         {{"points", {vec(p.narrowest_a), vec(p.narrowest_b)}},
                          {"width", p.width},
                          {"envelope_gap", p.envelope_gap}}},
                        {"axis", vec(p.axis)},
                        {"centreline", line}});
  }
  return {{"format", "fghocbf.query"},
          {"version", 1},
          {"blades", pr.blades},
          {"queries", queries},
          {"passages", passages}};
}

}  // namespace fg::verify_tool
