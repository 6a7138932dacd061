#include "envelope/embree/embree_device.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace {

// One triangle in the plane z = 1 around (0.5, 0.5), a ray from `from` straight up.
float hit_distance(const fg::EmbreeDevice& dev, const Eigen::Vector3d& origin, const Eigen::Vector3d& from) {
  fg::TriangleMesh m;
  m.vertices = {{0, 0, 1}, {2, 0, 1}, {0, 2, 1}};
  m.triangles = {{0, 1, 2}};
  RTCScene scene = rtcNewScene(dev.get());
  RTCGeometry g = fg::triangle_geometry(dev.get(), m, origin);
  rtcAttachGeometry(scene, g);
  rtcReleaseGeometry(g);
  rtcCommitScene(scene);
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh{};
  const Eigen::Vector3d o = from - origin;
  rh.ray.org_x = float(o.x()), rh.ray.org_y = float(o.y()), rh.ray.org_z = float(o.z());
  rh.ray.dir_x = 0.0f, rh.ray.dir_y = 0.0f, rh.ray.dir_z = 1.0f;
  rh.ray.tnear = 0.0f;
  rh.ray.tfar = std::numeric_limits<float>::infinity();
  rh.ray.mask = 0xFFFFFFFFu;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(scene, &ctx, &rh);
  const float t = rh.hit.geomID == RTC_INVALID_GEOMETRY_ID ? -1.0f : rh.ray.tfar;
  rtcReleaseScene(scene);
  return t;
}

TEST(EmbreeDevice, TriangleGeometryIsHitWhereItIs) {
  const fg::EmbreeDevice dev("threads=1");
  ASSERT_NE(dev.get(), nullptr);
  EXPECT_FLOAT_EQ(hit_distance(dev, Eigen::Vector3d::Zero(), {0.5, 0.5, 0.0}), 1.0f);
  EXPECT_LT(hit_distance(dev, Eigen::Vector3d::Zero(), {3.0, 3.0, 0.0}), 0.0f);  // beside it
}

TEST(EmbreeDevice, OriginShiftsTheStoredVertices) {
  // Vertices stored relative to origin: a ray given in the same frame hits at the same distance.
  const fg::EmbreeDevice dev;
  const Eigen::Vector3d origin(0.25, 0.25, -0.5);
  EXPECT_FLOAT_EQ(hit_distance(dev, origin, {0.5, 0.5, 0.25}), 0.75f);
}

}  // namespace
