// The one Embree 3 set-up of the project: a device and a triangle mesh uploaded as Embree
// geometry. Used by verify's RayScene (embree_scene.hpp) and by libplot's endoscope view
// (render_view.hpp), each building its own scene on it. Its own target (fg_envelope_embree:
// geometry + Embree, nothing else), so that the plots can share it without linking the rest of
// libenvelope. This header includes Embree.
#pragma once
#include <embree3/rtcore.h>

#include <Eigen/Core>

#include "geometry/triangle_mesh.hpp"

namespace fg {

// An Embree device, released with the object. config: Embree's configuration string (nullptr:
// Embree's defaults, e.g. "threads=1" for one thread). Throws std::runtime_error
// "embree: cannot create device (error N)" if Embree refuses.
class EmbreeDevice {
 public:
  explicit EmbreeDevice(const char* config = nullptr);
  ~EmbreeDevice();
  EmbreeDevice(const EmbreeDevice&) = delete;
  EmbreeDevice& operator=(const EmbreeDevice&) = delete;
  RTCDevice get() const { return device_; }

 private:
  RTCDevice device_ = nullptr;
};

// mesh as committed Embree triangle geometry; the caller attaches and releases it. Vertices are
// stored as float(v - origin): an origin near where rays start (a camera) keeps float precision
// where it matters; Zero stores the world coordinates.
RTCGeometry triangle_geometry(RTCDevice device, const TriangleMesh& mesh,
                              const Eigen::Vector3d& origin = Eigen::Vector3d::Zero());

// A ray query from origin along direction (both as float, in the geometry's stored frame) over
// t in [0, infinity), every mask bit, no hit yet: ready for rtcIntersect1.
RTCRayHit ray_hit(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction);

}  // namespace fg
