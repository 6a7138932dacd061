// fg-plot endoscope: frames seen from the tool tip along a safe trajectory (rendered by
// render_view, libenvelope/verify) laid out as one PNG strip, and optionally an MJPG video.
#pragma once
#include <optional>
#include <Eigen/Core>
#include <string>
#include <vector>

#include <functional>

#include "formats/trajectory_csv.hpp"
#include "geometry/superellipsoid.hpp"
#include "geometry/triangle_mesh.hpp"
#include "plot/arm_pose.hpp"
#include "plot/plot_image.hpp"
#include "plot/render_view.hpp"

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
// window: only rows with t inside it (frame_rows of arm_pose.hpp).
std::vector<TipSample> tip_samples(const Table& safe, int frames, const std::string& file,
                                   const TimeWindow& window = {});

struct EndoscopeStripOptions {
  int columns = 4;  // frames per row of the strip
  std::string title = "Endoscope view from the tool tip along the safe trajectory";
  std::vector<Color> envelope_colors;  // legend swatches, one per super-ellipsoid (may be empty)
  std::string camera_note = "camera at the tip looking along the velocity";  // in the subtitle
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

// One endoscope frame: its time (s) and camera.
struct EndoscopeShot {
  double t = 0;
  ViewCamera camera;
};

// The camera of the real tool at an arm pose: at the tip, looking along the tool's z axis (the
// endoscope's shaft, the flange z axis), up = the tool's x axis.
ViewCamera tool_camera(const ArmPose& pose);

// `frames` shots at frame_rows of a safe trajectory. With a kinematics and q1..qN columns in the
// table: tool_camera of arm_poses (the real viewing axis, from q); otherwise (no kinematics, or a
// point-robot table without q) tip_camera along the velocity of tip_samples. from_q tells which.
// Throws as arm_poses / tip_samples.
struct EndoscopeShots {
  std::vector<EndoscopeShot> shots;
  bool from_q = false;
};
EndoscopeShots endoscope_shots(const Table& safe, int frames, const ArmKinematics& kinematics,
                               const std::string& file, const TimeWindow& window = {});

struct EndoscopeFigure : Figure {
  std::vector<Image> frames;                 // the rendered views, in order
  std::vector<std::size_t> envelope_pixels;  // per frame: pixels showing an envelope surface
  std::vector<std::size_t> blade_pixels;     // per frame: pixels showing the blade
  std::size_t frames_showing_envelope() const;  // frames with envelope_pixels > 0
};

// Pixels of all frames of one figure at most (shots x width x height): about 0.2 GB of frames
// and as much again for the strip; more is refused before rendering.
inline constexpr double kMaxEndoscopePixels = 64.0 * 1024 * 1024;

// Renders every shot (render_view with `view`; its palette and the strip's legend colours are
// cluster_color(i) when left empty), labels them "t = ... s" and lays them out as a strip.
// on_frame(k) is called after frame k is rendered (progress), if given. Throws
// std::invalid_argument beyond kMaxEndoscopePixels.
EndoscopeFigure plot_endoscope(const TriangleMesh& mesh, const std::vector<SuperEllipsoid>& envelope,
                               const std::vector<EndoscopeShot>& shots, RenderViewOptions view = {},
                               EndoscopeStripOptions strip = {},
                               const std::function<void(std::size_t)>& on_frame = {});

}  // namespace fg
