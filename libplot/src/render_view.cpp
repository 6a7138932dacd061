#include "plot/render_view.hpp"

#include <embree3/rtcore.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace fg {
namespace {
// The plots' cluster palette (plot_image.cpp), repeated here so verify does not link the plots.
constexpr std::uint8_t kPalette[12][3] = {{31, 119, 180},  {255, 127, 14},  {44, 160, 44},   {214, 39, 40},
                                          {148, 103, 189}, {140, 86, 75},   {227, 119, 194}, {188, 189, 34},
                                          {23, 190, 207},  {174, 199, 232}, {255, 152, 150}, {197, 176, 213}};

// Ray-box slab test against the super-ellipsoid's local box [-s, s]: the line's parameter range.
bool slab(const SuperEllipsoid& se, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double* t0,
          double* t1) {
  const Eigen::Vector3d ol = se.local(o), dl = se.rotation.transpose() * d;
  double lo = 0.0, hi = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    const double s = se.semi_axes[i];
    if (std::abs(dl[i]) < 1e-300) {
      if (std::abs(ol[i]) > s) return false;
      continue;
    }
    double a = (-s - ol[i]) / dl[i], b = (s - ol[i]) / dl[i];
    if (a > b) std::swap(a, b);
    lo = std::max(lo, a);
    hi = std::min(hi, b);
  }
  *t0 = lo;
  *t1 = hi;
  return lo <= hi;
}

struct Device {
  RTCDevice dev = nullptr;
  RTCScene scene = nullptr;
  ~Device() {
    if (scene) rtcReleaseScene(scene);
    if (dev) rtcReleaseDevice(dev);
  }
};
}  // namespace

ViewCamera tip_camera(const Eigen::Vector3d& p, const Eigen::Vector3d& v, const Eigen::Vector3d& fallback) {
  ViewCamera c;
  c.position = p;
  c.forward = v.norm() > 0 ? v.normalized() : fallback.normalized();
  c.up = std::abs(c.forward.z()) > 0.95 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitZ();
  return c;
}

double ray_enter_superellipsoid(const SuperEllipsoid& se, const Eigen::Vector3d& o,
                                const Eigen::Vector3d& d) {
  double t0, t1;
  if (!slab(se, o, d, &t0, &t1)) return -1.0;
  auto f = [&](double t) { return se.level(o + t * d); };
  if (t0 <= 0.0 && f(0.0) <= 1.0) return 0.0;
  // level is convex along the line (a sum of convex |.|^(2n) of affine functions): golden-section
  // search for its minimum inside the slab, then bisection on the decreasing side.
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double a = t0, b = t1;
  double c = b - g * (b - a), e = a + g * (b - a), fc = f(c), fe = f(e);
  for (int it = 0; it < 80 && b - a > 1e-12 * (1.0 + b); ++it) {
    if (fc < fe) {
      b = e;
      e = c;
      fe = fc;
      c = b - g * (b - a);
      fc = f(c);
    } else {
      a = c;
      c = e;
      fc = fe;
      e = a + g * (b - a);
      fe = f(e);
    }
  }
  const double tm = 0.5 * (a + b);
  if (f(tm) > 1.0) return -1.0;
  double lo = t0, hi = tm;  // f(lo) >= 1 >= f(hi)
  for (int it = 0; it < 100 && hi - lo > 1e-13 * (1.0 + hi); ++it) {
    const double mid = 0.5 * (lo + hi);
    (f(mid) > 1.0 ? lo : hi) = mid;
  }
  return hi;
}

RenderedView render_view(const TriangleMesh& mesh, const std::vector<SuperEllipsoid>& envelope,
                         const ViewCamera& cam, const RenderViewOptions& opt) {
  if (opt.width < 8 || opt.height < 8 || opt.width > 8192 || opt.height > 8192)
    throw std::invalid_argument("render_view: image size must be 8..8192 pixels, got " +
                                std::to_string(opt.width) + " x " + std::to_string(opt.height));
  if (!(opt.fov_deg > 0.0 && opt.fov_deg < 170.0))
    throw std::invalid_argument("render_view: fov_deg must be in (0, 170)");
  if (!(opt.envelope_alpha >= 0.0 && opt.envelope_alpha <= 1.0))
    throw std::invalid_argument("render_view: envelope_alpha must be in [0, 1]");
  if (!opt.palette_rgb.empty() && opt.palette_rgb.size() != 3 * envelope.size())
    throw std::invalid_argument("render_view: palette_rgb needs 3 bytes per super-ellipsoid");
  const Eigen::Vector3d fwd = cam.forward.normalized();
  Eigen::Vector3d right = fwd.cross(cam.up);
  if (!(cam.forward.norm() > 0) || !(right.norm() > 1e-9) || !cam.position.allFinite())
    throw std::invalid_argument("render_view: camera forward must be non-zero and not parallel to up");
  right.normalize();
  const Eigen::Vector3d up = right.cross(fwd);

  Device d;
  d.dev = rtcNewDevice("threads=1");
  if (!d.dev) throw std::runtime_error("render_view: Embree device could not be created");
  d.scene = rtcNewScene(d.dev);
  rtcSetSceneFlags(d.scene, RTC_SCENE_FLAG_ROBUST);
  if (!mesh.triangles.empty()) {
    RTCGeometry geom = rtcNewGeometry(d.dev, RTC_GEOMETRY_TYPE_TRIANGLE);
    // Vertices relative to the camera: float precision where it matters, near the tip.
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                           3 * sizeof(float), mesh.vertices.size()));
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
      for (int k = 0; k < 3; ++k) vb[3 * i + k] = static_cast<float>(mesh.vertices[i][k] - cam.position[k]);
    auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
        geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), mesh.triangles.size()));
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
      for (int k = 0; k < 3; ++k) ib[3 * t + k] = static_cast<unsigned>(mesh.triangles[t][k]);
    rtcCommitGeometry(geom);
    rtcAttachGeometry(d.scene, geom);
    rtcReleaseGeometry(geom);
  }
  rtcCommitScene(d.scene);

  RenderedView out;
  out.width = opt.width;
  out.height = opt.height;
  out.bgr.resize(static_cast<std::size_t>(opt.width) * opt.height * 3);
  const double f = 0.5 * opt.width / std::tan(0.5 * opt.fov_deg * 3.14159265358979323846 / 180.0);
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  for (int r = 0; r < opt.height; ++r)
    for (int c = 0; c < opt.width; ++c) {
      const Eigen::Vector3d dir =
          (fwd + ((c + 0.5) - 0.5 * opt.width) / f * right - ((r + 0.5) - 0.5 * opt.height) / f * up)
              .normalized();
      RTCRayHit rh;
      rh.ray.org_x = rh.ray.org_y = rh.ray.org_z = 0.0f;
      rh.ray.dir_x = static_cast<float>(dir.x());
      rh.ray.dir_y = static_cast<float>(dir.y());
      rh.ray.dir_z = static_cast<float>(dir.z());
      rh.ray.tnear = 0.0f;
      rh.ray.tfar = std::numeric_limits<float>::infinity();
      rh.ray.mask = 0xFFFFFFFFu;
      rh.ray.flags = 0;
      rh.ray.time = 0.0f;
      rh.ray.id = 0;
      rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
      rtcIntersect1(d.scene, &ctx, &rh);
      double px[3] = {double(kViewBackground[0]), double(kViewBackground[1]), double(kViewBackground[2])};
      double t_blade = std::numeric_limits<double>::infinity();
      if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID) {
        const Eigen::Vector3d n = mesh.normal(rh.hit.primID);
        const double g = 40.0 + 190.0 * std::abs(n.dot(dir));
        px[0] = px[1] = px[2] = g;
        t_blade = rh.ray.tfar;
        ++out.blade_pixels;
      }
      int best = -1;
      double t_best = t_blade;
      for (std::size_t i = 0; i < envelope.size(); ++i) {
        const double t = ray_enter_superellipsoid(envelope[i], cam.position, dir);
        if (t >= 0.0 && t < t_best) {
          t_best = t;
          best = static_cast<int>(i);
        }
      }
      if (best >= 0) {
        const std::uint8_t* rgb = opt.palette_rgb.empty() ? kPalette[best % 12] : &opt.palette_rgb[3 * best];
        const double a = opt.envelope_alpha;
        px[0] = (1 - a) * px[0] + a * rgb[2];
        px[1] = (1 - a) * px[1] + a * rgb[1];
        px[2] = (1 - a) * px[2] + a * rgb[0];
        ++out.envelope_pixels;
      }
      std::uint8_t* o = &out.bgr[(static_cast<std::size_t>(r) * opt.width + c) * 3];
      for (int k = 0; k < 3; ++k)
        o[k] = static_cast<std::uint8_t>(std::lround(std::clamp(px[k], 0.0, 255.0)));
    }
  return out;
}

}  // namespace fg
