// fg-plot endoscope: frames seen from the tool tip along a safe trajectory (rendered by
// render_view, libenvelope/verify) laid out as one PNG strip, and optionally an MJPG video.
#pragma once
#include <optional>
#include <Eigen/Core>
#include <string>
#include <vector>

#include "plot/plot_image.hpp"
#include "formats/trajectory_csv.hpp"

namespace fg {

// One camera pose along the trajectory: time (s), tip position (m) and velocity (m/s), base frame.
struct TipSample {
  double t = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
};

// `frames` samples of a safe-trajectory table (t,x,y,z required), at rows spread evenly from the
// first to the last (row round(i (N-1) / (frames-1)); a single frame is the middle row). Velocity
// from vx,vy,vz when present, else a central difference (one-sided at the ends).
// Throws InputError "<file>: ..." for missing columns or no rows, std::invalid_argument for frames < 1.
std::vector<TipSample> tip_samples(const Table& safe, int frames, const std::string& file);

struct EndoscopeStripOptions {
  int columns = 4;  // frames per row of the strip
  std::string title = "Endoscope view from the tool tip along the safe trajectory";
  std::vector<Color> envelope_colors;  // legend swatches, one per super-ellipsoid (may be empty)
};

// frames: non-empty, all the same size (>= 8 x 8); labels: one per frame. Panels "frame0",
// "frame1", ...: PanelMap x, y, width, height is where the frame sits; frame pixel (c, r) is picture
// pixel (x + c, y + r). Throws std::invalid_argument on bad shapes.
Figure plot_endoscope_strip(const std::vector<Image>& frames, const std::vector<std::string>& labels,
                            const EndoscopeStripOptions& opt = {});

// The frames as the bytes of an MJPG .avi at `fps`, or nullopt if OpenCV's video writer cannot
// open MJPG here.
std::optional<std::string> encode_endoscope_video(const std::vector<Image>& frames, double fps = 4.0);

// Writes the frames as an MJPG .avi at `fps`, atomically (temporary file beside `path`, renamed
// on success). Returns false, writing nothing, if OpenCV's video writer cannot open MJPG here.
// Throws InputError for "-" or an input path as target.
bool write_endoscope_video(const std::vector<Image>& frames, const std::string& path, double fps = 4.0,
                           const std::vector<std::string>& inputs = {});

}  // namespace fg
