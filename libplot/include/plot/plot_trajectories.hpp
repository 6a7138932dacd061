// fg-plot trajectories: the paper's Fig. 7 - the reference and the safe trajectories of several
// methods around the envelope.
//   Panels: "3d" (oblique orthographic view), "top" (XY, looking down -z), both with the
//   super-ellipsoid outlines filled light; "detour" (bar chart of the detour length per method,
//   mm); "error" (tracking error |p(t) - p_ref(t)| over t, mm against s). The reference is a dark
//   dashed line, method i is drawn in method_color(name, i, opt.method_colors); each safe trajectory's last point
//   carries a filled disc (radius 5, exact colour) in the 3d and top panels, and each error
//   curve's last point one of radius 4.
#pragma once
#include <Eigen/Core>
#include <string>
#include <vector>

#include "plot/plot_image.hpp"
#include "geometry/superellipsoid.hpp"
#include "formats/trajectory_csv.hpp"

namespace fg {

// One method's safe trajectory with the reference at the same times.
struct TrajectorySeries {
  std::string name;                        // "fg-hocbf", "hocbf", "apf", ...
  std::vector<double> t;                   // s
  std::vector<Eigen::Vector3d> position;   // end effector, metres, base frame
  std::vector<Eigen::Vector3d> reference;  // reference position at t, metres
};

// From a safe-trajectory table (formats/README.md: t,x,y,z,...,xr,yr,zr): the reference is taken from
// xr,yr,zr when present, else interpolated linearly in t from `ref` (held at its end values
// outside its time span). Throws InputError "<file>: ..." if t/x/y/z are missing or there are
// no rows.
TrajectorySeries series_from_table(const Table& safe, const std::string& name, const Reference& ref,
                                   const std::string& file);

// The detour length as the paper's Fig. 7(c) measures it: max over t of |p(t) - p_ref(t)| (m).
double detour_length(const TrajectorySeries& s);

struct PlotTrajectoriesOptions {
  int width = 1600, height = 1250;  // pixels; at least 600 x 450
  double azimuth_deg = -60.0;       // "3d" panel view direction, as in PlotEnvelopeOptions
  double elevation_deg = 30.0;
  std::string title = "Reference and safe trajectories (Fig. 7)";
  MethodColors method_colors;  // the caller's method -> colour table (plot_image.hpp); empty: palette
  // Stops: where the tip's speed (central differences of position over t) stays below
  // stop_speed (m/s) for longer than stop_time (s), the 3d and top panels get a hollow square
  // (side 13 pixels, the series' colour) at the stop's first position and the error panel a band
  // over its interval, so that "stopped" differs from "went round". stop_time <= 0: none.
  double stop_speed = 0.001, stop_time = 0.2;
};

// The stops of one series as above: [begin, end] times (s), in order.
std::vector<std::pair<double, double>> trajectory_stops(const TrajectorySeries& s, double stop_speed, double stop_time);

struct TrajectoryFigure : Figure {
  std::vector<double> detour;  // detour_length per series, in input order
  std::vector<Color> colors;   // the colour used for each series
  std::vector<std::vector<std::pair<double, double>>> stops;  // trajectory_stops per series
};

// envelope: the obstacles (may be empty); ref: the reference trajectory (at least 1 sample);
// safe: at least one series, each non-empty with position/reference/t of equal length.
// "detour" panel: bar i covers u in [i + 0.15, i + 0.85], v = detour (m). "error" panel: u = t (s),
// v = error (m), u padded by 2% of the time span. Throws std::invalid_argument on bad shapes.
TrajectoryFigure plot_trajectories(const std::vector<SuperEllipsoid>& envelope, const Reference& ref,
                                   const std::vector<TrajectorySeries>& safe,
                                   const PlotTrajectoriesOptions& opt = {});

}  // namespace fg
