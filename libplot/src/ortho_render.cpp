#include "ortho_render.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "envelope/embree/embree_device.hpp"
#include "geometry/ray_superellipsoid.hpp"

namespace fg::plot {
namespace {
constexpr double kNone = std::numeric_limits<double>::infinity();

// Entry t of the unit ray into the sphere (centre c, radius r), or kNone.
double ray_sphere(const Eigen::Vector3d& c, double r, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  const Eigen::Vector3d oc = o - c;
  const double b = d.dot(oc), h = b * b - (oc.squaredNorm() - r * r);
  if (h < 0) return kNone;
  const double s = std::sqrt(h), t0 = -b - s, t1 = -b + s;
  if (t1 < 0) return kNone;
  return std::max(t0, 0.0);
}

// The capsule's outward normal at a surface point x: away from the nearest axis point.
Eigen::Vector3d capsule_normal(const Capsule& c, const Eigen::Vector3d& x) {
  const Eigen::Vector3d ba = c.b - c.a;
  const double l2 = ba.squaredNorm();
  const double s = l2 > 0 ? std::clamp((x - c.a).dot(ba) / l2, 0.0, 1.0) : 0.0;
  const Eigen::Vector3d n = x - (c.a + s * ba);
  return n.norm() > 0 ? n.normalized() : Eigen::Vector3d::UnitZ();
}

// A primitive's box on the panel's (u, v) plane: pixels outside it skip the primitive.
struct UvBox {
  double u0 = kNone, u1 = -kNone, v0 = kNone, v1 = -kNone;
  void add(const Eigen::Vector2d& uv, double pad) {
    u0 = std::min(u0, uv[0] - pad);
    u1 = std::max(u1, uv[0] + pad);
    v0 = std::min(v0, uv[1] - pad);
    v1 = std::max(v1, uv[1] + pad);
  }
  bool has(double u, double v) const { return u >= u0 && u <= u1 && v >= v0 && v <= v1; }
};

Color shade(Color c, const Eigen::Vector3d& n, const Eigen::Vector3d& w) {
  const double k = 0.35 + 0.65 * std::abs(n.dot(w));
  auto ch = [k](std::uint8_t x) { return static_cast<std::uint8_t>(std::lround(std::clamp(k * x, 0.0, 255.0))); };
  return Color{ch(c.r), ch(c.g), ch(c.b)};
}
}  // namespace

double ray_capsule(const Capsule& c, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  double best = std::min(ray_sphere(c.a, c.radius, o, d), ray_sphere(c.b, c.radius, o, d));
  // The cylinder's side: |(x - a) x u|^2 = r^2 with x = o + t d, between the end planes.
  const Eigen::Vector3d ba = c.b - c.a;
  const double L = ba.norm();
  if (L > 0) {
    const Eigen::Vector3d u = ba / L, oa = o - c.a;
    const Eigen::Vector3d dp = d - d.dot(u) * u, op = oa - oa.dot(u) * u;
    const double A = dp.squaredNorm(), B = dp.dot(op), C = op.squaredNorm() - c.radius * c.radius;
    if (A > 1e-14) {
      const double h = B * B - A * C;
      if (h >= 0) {
        // The side's near root only: an entry through an end lies inside that end's sphere,
        // whose own entry comes first.
        const double t = (-B - std::sqrt(h)) / A, y = (oa + t * d).dot(u);
        if (t >= 0 && y >= 0 && y <= L) best = std::min(best, t);
      }
    }
  }
  return best == kNone ? -1.0 : best;
}

namespace {
// The mesh as an Embree scene in world coordinates, released with it.
struct OrthoMesh {
  EmbreeDevice device{"threads=1"};
  RTCScene scene = nullptr;
  explicit OrthoMesh(const TriangleMesh& mesh) : scene(rtcNewScene(device.get())) {
    rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
    if (!mesh.triangles.empty()) {
      RTCGeometry geom = triangle_geometry(device.get(), mesh);
      rtcAttachGeometry(scene, geom);
      rtcReleaseGeometry(geom);
    }
    rtcCommitScene(scene);
  }
  ~OrthoMesh() { rtcReleaseScene(scene); }
  OrthoMesh(const OrthoMesh&) = delete;
  OrthoMesh& operator=(const OrthoMesh&) = delete;
  // Distance along the unit ray to the first triangle (kNone: a miss), its triangle in tri.
  double hit(const Eigen::Vector3d& o, const Eigen::Vector3d& d, unsigned& tri) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh = ray_hit(o, d);
    rtcIntersect1(scene, &ctx, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return kNone;
    tri = rh.hit.primID;
    return rh.ray.tfar;
  }
};
}  // namespace

void render_ortho(cv::Mat& img, const PanelMap& p, const std::vector<SuperEllipsoid>& envelope,
                  const std::vector<ShadedCapsule>& capsules, Color envelope_color, double alpha,
                  const TriangleMesh* mesh) {
  const Eigen::Vector3d U = p.view.row(0).transpose(), V = p.view.row(1).transpose(), W = U.cross(V);
  // Rays start in front of everything: beyond the largest depth along W, plus a metre.
  double depth = -kNone;
  std::vector<UvBox> env_box(envelope.size()), cap_box(capsules.size());
  for (std::size_t i = 0; i < envelope.size(); ++i) {
    Eigen::Vector3d lo, hi;
    envelope[i].aabb(lo, hi);
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d x(k & 1 ? hi[0] : lo[0], k & 2 ? hi[1] : lo[1], k & 4 ? hi[2] : lo[2]);
      env_box[i].add(p.view * x, 0.0);
      depth = std::max(depth, W.dot(x));
    }
  }
  for (std::size_t i = 0; i < capsules.size(); ++i) {
    const Capsule& c = capsules[i].capsule;
    for (const Eigen::Vector3d& x : {c.a, c.b}) {
      cap_box[i].add(p.view * x, c.radius);
      depth = std::max(depth, W.dot(x) + c.radius);
    }
  }
  std::unique_ptr<OrthoMesh> scene;
  if (mesh && !mesh->triangles.empty()) {
    scene = std::make_unique<OrthoMesh>(*mesh);
    for (const Eigen::Vector3d& x : mesh->vertices) depth = std::max(depth, W.dot(x));
  }
  if (!std::isfinite(depth)) return;
  depth += 1.0;
  std::vector<std::pair<double, std::size_t>> entered;
  for (int r = 0; r < p.height; ++r)
    for (int cidx = 0; cidx < p.width; ++cidx) {
      const double u = p.u_lo + (p.u_hi - p.u_lo) * cidx / p.width;
      const double v = p.v_lo + (p.v_hi - p.v_lo) * (p.height - r) / p.height;
      const Eigen::Vector3d o = u * U + v * V + depth * W, d = -W;
      double t_arm = kNone;
      int hit = -1;
      for (std::size_t i = 0; i < capsules.size(); ++i) {
        if (!cap_box[i].has(u, v)) continue;
        const double t = ray_capsule(capsules[i].capsule, o, d);
        if (t >= 0 && t < t_arm) {
          t_arm = t;
          hit = static_cast<int>(i);
        }
      }
      unsigned tri = 0;
      const double t_mesh = scene ? scene->hit(o, d, tri) : kNone;
      const bool mesh_front = t_mesh < t_arm;
      if (mesh_front) hit = -1;
      const double t_front = std::min(t_arm, t_mesh);
      entered.clear();
      for (std::size_t i = 0; i < envelope.size(); ++i) {
        if (!env_box[i].has(u, v)) continue;
        const RayInterval ri = intersect_ray_superellipsoid(envelope[i], o, d);
        if (ri.hit && ri.t_exit >= 0 && ri.t_enter < t_front) entered.emplace_back(std::max(ri.t_enter, 0.0), i);
      }
      if (hit < 0 && !mesh_front && entered.empty()) continue;
      cv::Vec3b& px = img.at<cv::Vec3b>(p.y + r, p.x + cidx);
      double bgr[3] = {double(px[0]), double(px[1]), double(px[2])};
      if (mesh_front) {
        const Color s = shade(kOrthoMeshColor, mesh->normal(tri), W);
        bgr[0] = s.b, bgr[1] = s.g, bgr[2] = s.r;
      } else if (hit >= 0) {
        const Color s = shade(capsules[hit].color, capsule_normal(capsules[hit].capsule, o + t_arm * d), W);
        bgr[0] = s.b, bgr[1] = s.g, bgr[2] = s.r;
      }
      std::sort(entered.begin(), entered.end(), std::greater<>());
      for (const auto& [t, i] : entered) {
        const Eigen::Vector3d g = envelope[i].gradient(o + t * d);
        const Color s = shade(envelope_color, g.norm() > 0 ? Eigen::Vector3d(g.normalized()) : W, W);
        bgr[0] = (1 - alpha) * bgr[0] + alpha * s.b;
        bgr[1] = (1 - alpha) * bgr[1] + alpha * s.g;
        bgr[2] = (1 - alpha) * bgr[2] + alpha * s.r;
      }
      for (int k = 0; k < 3; ++k) px[k] = static_cast<std::uint8_t>(std::lround(std::clamp(bgr[k], 0.0, 255.0)));
    }
}

}  // namespace fg::plot
