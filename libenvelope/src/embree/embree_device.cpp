#include "envelope/embree/embree_device.hpp"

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

}  // namespace fg
