#include "envelope/embree/embree_device.hpp"

#include <limits>
#include <stdexcept>
#include <string>

namespace fg {

EmbreeDevice::EmbreeDevice(const char* config) : device_(rtcNewDevice(config)) {
  if (!device_)
    throw std::runtime_error("embree: cannot create device (error " + std::to_string(rtcGetDeviceError(nullptr)) +
                             ")");
}

EmbreeDevice::~EmbreeDevice() {
  if (device_) rtcReleaseDevice(device_);
}

RTCGeometry triangle_geometry(RTCDevice device, const TriangleMesh& mesh, const Eigen::Vector3d& origin) {
  RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                        3 * sizeof(float), mesh.vertices.size()));
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
    for (int k = 0; k < 3; ++k) v[3 * i + std::size_t(k)] = static_cast<float>(mesh.vertices[i][k] - origin[k]);
  auto* ix = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                            3 * sizeof(unsigned), mesh.triangles.size()));
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i)
    for (int k = 0; k < 3; ++k) ix[3 * i + std::size_t(k)] = static_cast<unsigned>(mesh.triangles[i][k]);
  rtcCommitGeometry(g);
  return g;
}

RTCRayHit ray_hit(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) {
  RTCRayHit rh;
  rh.ray.org_x = static_cast<float>(origin.x());
  rh.ray.org_y = static_cast<float>(origin.y());
  rh.ray.org_z = static_cast<float>(origin.z());
  rh.ray.dir_x = static_cast<float>(direction.x());
  rh.ray.dir_y = static_cast<float>(direction.y());
  rh.ray.dir_z = static_cast<float>(direction.z());
  rh.ray.tnear = 0.0f;
  rh.ray.tfar = std::numeric_limits<float>::infinity();
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.flags = 0;
  rh.ray.time = 0.0f;
  rh.ray.id = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  return rh;
}

}  // namespace fg
