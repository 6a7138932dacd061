#include "plot/render_view.hpp"

#include "envelope/embree/embree_device.hpp"
#include "geometry/ray_superellipsoid.hpp"
#include "plot/plot_image.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace fg {
namespace {
// The scene of the blade mesh, vertices relative to the camera (float precision where it
// matters, near the tip), released with it.
struct MeshScene {
  RTCScene scene = nullptr;
  MeshScene(RTCDevice dev, const TriangleMesh& mesh, const Eigen::Vector3d& camera) : scene(rtcNewScene(dev)) {
    rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
    if (!mesh.triangles.empty()) {
      RTCGeometry geom = triangle_geometry(dev, mesh, camera);
      rtcAttachGeometry(scene, geom);
      rtcReleaseGeometry(geom);
    }
    rtcCommitScene(scene);
  }
  ~MeshScene() {
    if (scene) rtcReleaseScene(scene);
  }
  MeshScene(const MeshScene&) = delete;
  MeshScene& operator=(const MeshScene&) = delete;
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
  const RayInterval r = intersect_ray_superellipsoid(se, o, d);
  if (!r.hit || r.t_exit < 0.0) return -1.0;
  return std::max(0.0, r.t_enter);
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

  const EmbreeDevice device("threads=1");
  const MeshScene d(device.get(), mesh, cam.position);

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
      RTCRayHit rh = ray_hit(Eigen::Vector3d::Zero(), dir);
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
        const std::uint8_t* own = opt.palette_rgb.empty() ? nullptr : &opt.palette_rgb[3 * best];
        const Color rgb = own ? Color{own[0], own[1], own[2]} : cluster_color(best);
        const double a = opt.envelope_alpha;
        px[0] = (1 - a) * px[0] + a * rgb.b;
        px[1] = (1 - a) * px[1] + a * rgb.g;
        px[2] = (1 - a) * px[2] + a * rgb.r;
        ++out.envelope_pixels;
      }
      std::uint8_t* o = &out.bgr[(static_cast<std::size_t>(r) * opt.width + c) * 3];
      for (int k = 0; k < 3; ++k)
        o[k] = static_cast<std::uint8_t>(std::lround(std::clamp(px[k], 0.0, 255.0)));
    }
  return out;
}

}  // namespace fg
