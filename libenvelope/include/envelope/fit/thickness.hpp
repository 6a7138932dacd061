// Surface thickness t of a closed thin shell (a blade) measured from its point cloud: for a
// deterministic subset of points p (every stride-th), the distance along -n(p) to the nearest
// point of the OPPOSITE face (normal . n(p) < -0.5) lying within `ray_radius` of that ray; t is
// the median over the points whose ray found one (the paper's t of eq. 9, read as the typical
// wall thickness). ray_radius defaults to 2x the median nearest-neighbour spacing of the subset.
#pragma once
#include <Eigen/Core>
#include <vector>

namespace fg {

struct ThicknessOptions {
  int max_probes = 400;     // points whose rays are cast (evenly strided)
  double ray_radius = 0.0;  // m; 0 = 2 x median nearest-neighbour spacing
};

struct ThicknessResult {
  enum class Status { ok, no_opposite_face };
  Status status = Status::no_opposite_face;
  double thickness = 0.0;  // m
  int hits = 0;            // rays that met the opposite face
};

// points: N x 3 metres; normals: N unit outward normals. Throws std::invalid_argument if sizes differ or N == 0.
ThicknessResult measure_thickness(const std::vector<Eigen::Vector3d>& points,
                                  const std::vector<Eigen::Vector3d>& normals, const ThicknessOptions& opt = {});

}  // namespace fg
