#include "envelope/verify/embree_scene.hpp"

#include <Eigen/Geometry>
#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "envelope/embree/embree_device.hpp"
#include "geometry/ray_superellipsoid.hpp"
#include "geometry/tessellate.hpp"

namespace fg {
namespace {

// The context Embree hands back to the user-geometry callbacks: the double ray and the query.
struct QueryContext {
  RTCIntersectContext rtc;  // first member: Embree passes &rtc back
  Eigen::Vector3d origin, direction;
  double t_near, t_far;
  bool collect;                         // true: record every interval, never shorten the ray
  std::vector<SceneInterval>* out;      // collect mode
  double best_t;                        // closest mode
  std::size_t best_id;
};

struct UserData {
  const std::vector<SuperEllipsoid>* envelope;
};

void bounds_callback(const RTCBoundsFunctionArguments* args) {
  const auto* ud = static_cast<const UserData*>(args->geometryUserPtr);
  const SuperEllipsoid& s = (*ud->envelope)[args->primID];
  Eigen::Vector3d lo, hi;
  s.aabb(lo, hi);
  // Pad for float rounding of the box and of the ray.
  const double pad = 1e-6 * s.semi_axes.maxCoeff() + 1e-7 * std::max(lo.cwiseAbs().maxCoeff(), hi.cwiseAbs().maxCoeff());
  RTCBounds* b = args->bounds_o;
  b->lower_x = std::nextafter(float(lo.x() - pad), -INFINITY);
  b->lower_y = std::nextafter(float(lo.y() - pad), -INFINITY);
  b->lower_z = std::nextafter(float(lo.z() - pad), -INFINITY);
  b->upper_x = std::nextafter(float(hi.x() + pad), INFINITY);
  b->upper_y = std::nextafter(float(hi.y() + pad), INFINITY);
  b->upper_z = std::nextafter(float(hi.z() + pad), INFINITY);
}

void intersect_callback(const RTCIntersectFunctionNArguments* args) {
  if (args->N != 1 || !args->valid[0]) return;
  const auto* ud = static_cast<const UserData*>(args->geometryUserPtr);
  auto* ctx = reinterpret_cast<QueryContext*>(args->context);
  const SuperEllipsoid& s = (*ud->envelope)[args->primID];
  // The same double computation as a direct call: results independent of the BVH.
  const Eigen::Vector3d u0 = s.local(ctx->origin).cwiseQuotient(s.semi_axes);
  const Eigen::Vector3d du = (s.rotation.transpose() * ctx->direction).cwiseQuotient(s.semi_axes);
  RayInterval r = intersect_ray_unit_superellipsoid(u0, du, s.exponent, ctx->collect);
  if (!r.hit) return;
  if (!ctx->collect && r.t_enter < ctx->t_near) r = intersect_ray_unit_superellipsoid(u0, du, s.exponent, true);
  const double a = std::max(r.t_enter, ctx->t_near), b = std::min(r.t_exit, ctx->t_far);
  if (a > b) return;
  if (ctx->collect) {
    ctx->out->push_back({a, b, args->primID});
    return;
  }
  const double t = r.t_enter >= ctx->t_near ? r.t_enter : r.t_exit;
  RTCRayHit* rh = reinterpret_cast<RTCRayHit*>(args->rayhit);
  // Nearer than what the traversal holds (a triangle, in float) and than the best body.
  if (t > ctx->t_far || t > double(rh->ray.tfar) || t > ctx->best_t || (t == ctx->best_t && args->primID > ctx->best_id))
    return;
  ctx->best_t = t;
  ctx->best_id = args->primID;
  rh->ray.tfar = std::nextafter(float(t), INFINITY);  // cull farther candidates, keep ties
  rh->hit.geomID = args->geomID;
  rh->hit.primID = args->primID;
  const Eigen::Vector3d g = s.gradient(ctx->origin + t * ctx->direction);
  rh->hit.Ng_x = float(g.x());
  rh->hit.Ng_y = float(g.y());
  rh->hit.Ng_z = float(g.z());
  rh->hit.u = rh->hit.v = 0.0f;
}

void occluded_callback(const RTCOccludedFunctionNArguments* args) {
  if (args->N != 1 || !args->valid[0]) return;
  const auto* ud = static_cast<const UserData*>(args->geometryUserPtr);
  auto* ctx = reinterpret_cast<QueryContext*>(args->context);
  const SuperEllipsoid& s = (*ud->envelope)[args->primID];
  const RayInterval r = intersect_ray_superellipsoid(s, ctx->origin, ctx->direction);
  if (r.hit && std::max(r.t_enter, ctx->t_near) <= std::min(r.t_exit, ctx->t_far))
    reinterpret_cast<RTCRay*>(args->ray)->tfar = -INFINITY;
}

// Moller-Trumbore in double; +inf when the line misses the triangle.
double ray_triangle(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& a,
                    const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d e1 = b - a, e2 = c - a;
  const Eigen::Vector3d p = d.cross(e2);
  const double det = e1.dot(p);
  if (det == 0.0) return INFINITY;
  const Eigen::Vector3d s = o - a;
  const double u = s.dot(p) / det;
  const Eigen::Vector3d q = s.cross(e1);
  const double v = d.dot(q) / det;
  const double tol = 1e-9;  // float traversal found it: accept rounding at shared edges
  if (u < -tol || v < -tol || u + v > 1.0 + tol) return INFINITY;
  return e2.dot(q) / det;
}

}  // namespace

struct RayScene::Impl {
  EmbreeDevice embree;
  RTCDevice device = embree.get();
  RTCScene scenes[3] = {nullptr, nullptr, nullptr};  // all, mesh, envelope
  const TriangleMesh* mesh = nullptr;
  const std::vector<SuperEllipsoid>* envelope = nullptr;
  RaySceneOptions opt;
  UserData user;
  TriangleMesh env_mesh;  // envelope_as_triangles
  std::size_t tris_per_body = 0;
  unsigned mesh_geom[3] = {RTC_INVALID_GEOMETRY_ID, RTC_INVALID_GEOMETRY_ID, RTC_INVALID_GEOMETRY_ID};

  ~Impl() {
    for (RTCScene s : scenes)
      if (s) rtcReleaseScene(s);
  }

  void add_envelope(RTCScene scene) {
    RTCGeometry g;
    if (opt.envelope_as_triangles) {
      g = triangle_geometry(device, env_mesh);
    } else {
      g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_USER);
      rtcSetGeometryUserPrimitiveCount(g, unsigned(envelope->size()));
      rtcSetGeometryUserData(g, &user);
      rtcSetGeometryBoundsFunction(g, bounds_callback, &user);
      rtcSetGeometryIntersectFunction(g, intersect_callback);
      rtcSetGeometryOccludedFunction(g, occluded_callback);
      rtcCommitGeometry(g);
    }
    rtcAttachGeometry(scene, g);
    rtcReleaseGeometry(g);
  }
};

RayScene::RayScene(const TriangleMesh* mesh, const std::vector<SuperEllipsoid>* envelope, const RaySceneOptions& opt)
    : impl_(std::make_unique<Impl>()) {
  Impl& I = *impl_;
  I.mesh = mesh && !mesh->triangles.empty() ? mesh : nullptr;
  I.envelope = envelope && !envelope->empty() ? envelope : nullptr;
  I.opt = opt;
  if (I.envelope) {
    I.user.envelope = I.envelope;
    if (opt.envelope_as_triangles) {
      I.env_mesh = tessellate(*I.envelope, opt.tessellation_level);
      I.tris_per_body = I.env_mesh.triangles.size() / I.envelope->size();
    }
  }
  for (int k = 0; k < 3; ++k) {
    I.scenes[k] = rtcNewScene(I.device);
    rtcSetSceneBuildQuality(I.scenes[k], RTC_BUILD_QUALITY_HIGH);
    if (I.mesh && k != 2) {
      RTCGeometry g = triangle_geometry(I.device, *I.mesh);
      I.mesh_geom[k] = rtcAttachGeometry(I.scenes[k], g);
      rtcReleaseGeometry(g);
    }
    if (I.envelope && k != 1) I.add_envelope(I.scenes[k]);
    rtcCommitScene(I.scenes[k]);
  }
  if (rtcGetDeviceError(I.device) != RTC_ERROR_NONE) throw std::runtime_error("embree: scene build failed");
}

RayScene::~RayScene() = default;

namespace {
void init_ray(RTCRayHit& rh, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_near, double t_far) {
  rh.ray.org_x = float(o.x());
  rh.ray.org_y = float(o.y());
  rh.ray.org_z = float(o.z());
  rh.ray.dir_x = float(d.x());
  rh.ray.dir_y = float(d.y());
  rh.ray.dir_z = float(d.z());
  // Float origin/direction move t by ~1e-7 relative: widen the float range, clip in double.
  const double pad = 1e-5 * (std::abs(t_near) + (std::isfinite(t_far) ? std::abs(t_far) : 0.0)) +
                     1e-6 * o.cwiseAbs().maxCoeff() / std::max(d.norm(), 1e-300);
  rh.ray.tnear = float(std::max(0.0, t_near - pad));
  rh.ray.tfar = std::isfinite(t_far) ? float(t_far + pad) : INFINITY;
  rh.ray.time = 0.0f;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
}

// One query: the closest hit (out null) or every interval (collect into out), in ctx and rh.
void intersect(RTCScene scene, const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double t_near,
               double t_far, std::vector<SceneInterval>* out, QueryContext& ctx, RTCRayHit& rh) {
  rtcInitIntersectContext(&ctx.rtc);
  ctx.origin = origin;
  ctx.direction = direction;
  ctx.t_near = t_near;
  ctx.t_far = t_far;
  ctx.collect = out != nullptr;
  ctx.out = out;
  ctx.best_t = INFINITY;
  ctx.best_id = 0;
  init_ray(rh, origin, direction, t_near, t_far);
  rtcIntersect1(scene, &ctx.rtc, &rh);
}
}  // namespace

SceneHit RayScene::first_hit(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double t_near,
                             double t_far, Target target) const {
  const Impl& I = *impl_;
  const int k = target == Target::all ? 0 : (target == Target::mesh ? 1 : 2);
  QueryContext ctx;
  RTCRayHit rh;
  intersect(I.scenes[k], origin, direction, t_near, t_far, nullptr, ctx, rh);
  SceneHit h;
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return h;
  if (rh.hit.geomID == I.mesh_geom[k]) {
    const Eigen::Vector3i& t = I.mesh->triangles[rh.hit.primID];
    double tt = ray_triangle(origin, direction, I.mesh->vertices[t[0]], I.mesh->vertices[t[1]], I.mesh->vertices[t[2]]);
    if (!std::isfinite(tt)) tt = rh.ray.tfar;
    if (ctx.best_t <= tt) {  // a super-ellipsoid found earlier in double precision
      h.kind = SceneHit::Kind::envelope;
      h.t = ctx.best_t;
      h.primitive = ctx.best_id;
    } else if (tt >= t_near && tt <= t_far) {
      h.kind = SceneHit::Kind::mesh;
      h.t = tt;
      h.primitive = rh.hit.primID;
    }
    return h;
  }
  if (I.opt.envelope_as_triangles) {
    const Eigen::Vector3i& t = I.env_mesh.triangles[rh.hit.primID];
    double tt = ray_triangle(origin, direction, I.env_mesh.vertices[t[0]], I.env_mesh.vertices[t[1]],
                             I.env_mesh.vertices[t[2]]);
    h.kind = SceneHit::Kind::envelope;
    h.t = std::isfinite(tt) ? tt : rh.ray.tfar;
    h.primitive = rh.hit.primID / I.tris_per_body;
    return h;
  }
  if (std::isfinite(ctx.best_t)) {
    h.kind = SceneHit::Kind::envelope;
    h.t = ctx.best_t;
    h.primitive = ctx.best_id;
  }
  return h;
}

void RayScene::envelope_intervals(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double t_near,
                                  double t_far, std::vector<SceneInterval>& out) const {
  const Impl& I = *impl_;
  if (I.opt.envelope_as_triangles) throw std::logic_error("RayScene::envelope_intervals: needs exact user geometry");
  out.clear();
  if (!I.envelope) return;
  QueryContext ctx;
  RTCRayHit rh;
  intersect(I.scenes[2], origin, direction, t_near, t_far, &out, ctx, rh);
  std::sort(out.begin(), out.end(), [](const SceneInterval& a, const SceneInterval& b) {
    return a.t_enter != b.t_enter ? a.t_enter < b.t_enter : a.superellipsoid < b.superellipsoid;
  });
}

double union_length(std::vector<SceneInterval> iv, double t_near, double t_far) {
  std::sort(iv.begin(), iv.end(), [](const SceneInterval& a, const SceneInterval& b) { return a.t_enter < b.t_enter; });
  double total = 0.0, cur_a = 0.0, cur_b = 0.0;
  bool open = false;
  for (const auto& i : iv) {
    const double a = std::max(i.t_enter, t_near), b = std::min(i.t_exit, t_far);
    if (a > b) continue;
    if (open && a <= cur_b) {
      cur_b = std::max(cur_b, b);
    } else {
      if (open) total += cur_b - cur_a;
      cur_a = a;
      cur_b = b;
      open = true;
    }
  }
  if (open) total += cur_b - cur_a;
  return total;
}

}  // namespace fg
