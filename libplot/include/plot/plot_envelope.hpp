// fg-plot envelope: a clustered point cloud and its super-ellipsoid envelope over the blade.
//   Four panels: orthographic "XY" (top, looking down -z), "XZ" (front, looking along +y), "YZ"
//   (side, looking along -x) and an "oblique" orthographic view; points coloured by cluster label
//   (cluster_color), each super-ellipsoid's projected outline (its silhouette: eq. 8's surface
//   projected, drawn in a darker shade of its cluster's colour), the optional mesh flat-shaded
//   underneath, tick labels in mm, a scale bar per panel, a legend and a title.
#pragma once
#include <string>
#include <vector>

#include "geometry/triangle_mesh.hpp"
#include "plot/plot_image.hpp"
#include "geometry/superellipsoid.hpp"
#include "formats/ply.hpp"

namespace fg {

struct PlotEnvelopeOptions {
  int width = 1600, height = 1250;  // pixels; at least 600 x 450
  double azimuth_deg = -60.0;       // oblique view: direction toward the viewer, from +x about +z
  double elevation_deg = 30.0;      //   and above the xy plane
  std::size_t max_points = 200000;  // larger clouds are thinned by a fixed stride (deterministic)
  std::string title = "Super-ellipsoid envelope";
};

// cloud: points in metres, base frame; labels optional (none: all grey), label i pairs with
//   envelope[i]. envelope: may be empty. mesh: may be null.
// Returns the picture and the panels "XY", "XZ", "YZ", "oblique" (PanelMap maps world points
// to pixels). Throws std::invalid_argument for labels/points size mismatch, a too small size,
// or nothing to draw (no points and no super-ellipsoids).
Figure plot_envelope(const PointCloud& cloud, const std::vector<SuperEllipsoid>& envelope,
                     const TriangleMesh* mesh = nullptr, const PlotEnvelopeOptions& opt = {});

}  // namespace fg
