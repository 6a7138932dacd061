#include "plot/plot_endoscope.hpp"

#include <stdlib.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <stdexcept>
#include <system_error>

#include "draw.hpp"
#include "formats/error.hpp"
#include "formats/io.hpp"

namespace fg {
namespace {
cv::Mat as_mat(const Image& f) {
  return cv::Mat(f.height, f.width, CV_8UC3, const_cast<std::uint8_t*>(f.bgr.data()));
}
void check_frames(const std::vector<Image>& frames, const char* who) {
  if (frames.empty()) throw std::invalid_argument(std::string(who) + ": no frames");
  for (const Image& f : frames)
    if (f.width != frames[0].width || f.height != frames[0].height || f.width < 8 || f.height < 8 ||
        f.bgr.size() != static_cast<std::size_t>(f.width) * f.height * 3)
      throw std::invalid_argument(std::string(who) + ": frames must share one size >= 8 x 8");
}
}  // namespace

std::vector<TipSample> tip_samples(const Table& safe, int frames, const std::string& file,
                                   const TimeWindow& window) {
  if (frames < 1)
    throw std::invalid_argument("tip_samples: frames must be >= 1, got " + std::to_string(frames));
  for (const char* c : {"t", "x", "y", "z"})
    if (safe.column(c) < 0) throw InputError(file + ": header: missing column '" + c + "'");
  const std::size_t n = safe.rows.size();
  if (n == 0) throw InputError(file + ": no rows");
  for (std::size_t r = 0; r < n; ++r)
    if (safe.rows[r].size() != safe.columns.size())
      throw InputError(file + ": row " + std::to_string(r + 1) + ": wrong field count");
  const int it = safe.column("t"), ix = safe.column("x"), iy = safe.column("y"), iz = safe.column("z");
  const int jx = safe.column("vx"), jy = safe.column("vy"), jz = safe.column("vz");
  if ((jx >= 0 || jy >= 0 || jz >= 0) && !(jx >= 0 && jy >= 0 && jz >= 0))
    throw InputError(file + ": header: vx, vy, vz come together or not at all");
  for (std::size_t r = 0; r < n; ++r) {
    const auto& row = safe.rows[r];
    for (int c : {ix, iy, iz, jx, jy, jz})
      if (c >= 0 && !(std::abs(row[c]) <= kMaxPlotCoordinate))
        throw InputError(file + ": row " + std::to_string(r + 1) + ": " + safe.columns[c] + " = " +
                         format_double(row[c]) + " is outside the plotting range (|c| <= " +
                         format_double(kMaxPlotCoordinate) + ")");
  }
  auto pos = [&](std::size_t r) {
    return Eigen::Vector3d(safe.rows[r][ix], safe.rows[r][iy], safe.rows[r][iz]);
  };
  std::vector<TipSample> out;
  for (const std::size_t r : frame_rows(safe, frames, window, file)) {
    TipSample s;
    s.t = safe.rows[r][it];
    s.position = pos(r);
    if (jx >= 0 && jy >= 0 && jz >= 0) {
      s.velocity = Eigen::Vector3d(safe.rows[r][jx], safe.rows[r][jy], safe.rows[r][jz]);
    } else if (n > 1) {
      const std::size_t a = r == 0 ? 0 : r - 1, b = r + 1 == n ? r : r + 1;
      const double dt = safe.rows[b][it] - safe.rows[a][it];
      if (dt > 0) s.velocity = (pos(b) - pos(a)) / dt;
    }
    out.push_back(s);
  }
  return out;
}

Figure plot_endoscope_strip(const std::vector<Image>& frames, const std::vector<std::string>& labels,
                            const EndoscopeStripOptions& opt) {
  check_frames(frames, "plot_endoscope_strip");
  if (labels.size() != frames.size())
    throw std::invalid_argument("plot_endoscope_strip: one label per frame needed");
  if (opt.columns < 1) throw std::invalid_argument("plot_endoscope_strip: columns must be >= 1");
  const int n = static_cast<int>(frames.size());
  const int cols = std::min(opt.columns, n), rows = (n + cols - 1) / cols;
  const int fw = frames[0].width, fh = frames[0].height, gap = 14, label_h = 28, top = 75;
  const int width = std::max(cols * (fw + gap) + gap, 640);
  // The legend: the blade and every super-ellipsoid, in rows along the bottom (each entry's swatch,
  // gap and label; a row is full at the figure's width).
  std::vector<plot::LegendEntry> entries{
      {"blade (headlight shading)", Color{170, 170, 170}, plot::LegendEntry::box}};
  for (std::size_t k = 0; k < opt.envelope_colors.size(); ++k)
    entries.push_back({"super-ellipsoid " + std::to_string(k), opt.envelope_colors[k], plot::LegendEntry::box});
  auto entry_width = [](const plot::LegendEntry& e) { return plot::legend_width({e}) + 24; };
  struct Slot {
    int x, row;
  };
  std::vector<Slot> slot;
  int lx = gap, lrow = 0;
  for (const plot::LegendEntry& e : entries) {
    if (lx > gap && lx + entry_width(e) > width - gap) lx = gap, ++lrow;
    slot.push_back({lx, lrow});
    lx += entry_width(e);
  }
  const int legend_h = 18 + 22 * (lrow + 1);
  const int height = top + rows * (fh + label_h + gap) + legend_h;
  cv::Mat img = plot::new_canvas(width, height);
  Figure fig;
  const int x0 = (width - (cols * (fw + gap) - gap)) / 2;
  for (int i = 0; i < n; ++i) {
    PanelMap p;
    p.name = "frame" + std::to_string(i);
    p.x = x0 + (i % cols) * (fw + gap);
    p.y = top + (i / cols) * (fh + label_h + gap);
    p.width = fw;
    p.height = fh;
    p.u_lo = 0;
    p.u_hi = fw;
    p.v_lo = 0;
    p.v_hi = fh;
    as_mat(frames[i]).copyTo(img(cv::Rect(p.x, p.y, fw, fh)));
    cv::rectangle(img, {p.x - 1, p.y - 1}, {p.x + fw, p.y + fh}, plot::cv_color(kAxis), 1, cv::LINE_8);
    plot::put_text(img, labels[i], p.x + fw / 2, p.y + fh + 19, 0.5, kAxis, 1);
    fig.panels.push_back(p);
  }
  for (std::size_t i = 0; i < entries.size(); ++i)
    plot::draw_legend(img, slot[i].x, height - legend_h + 8 + 22 * slot[i].row, "", {entries[i]});
  plot::draw_figure_title(
      img, opt.title,
      std::to_string(n) + " frames; " + opt.camera_note + "; envelope tinted");
  fig.image = plot::to_image(img);
  return fig;
}

ViewCamera tool_camera(const ArmPose& pose) {
  ViewCamera c;
  c.position = pose.tip;
  c.forward = pose.tool_axes.col(2);
  c.up = pose.tool_axes.col(0);
  return c;
}

EndoscopeShots endoscope_shots(const Table& safe, int frames, const ArmKinematics& kinematics,
                               const std::string& file, const TimeWindow& window) {
  EndoscopeShots out;
  if (kinematics && joint_columns(safe) > 0) {
    out.from_q = true;
    for (const ArmPose& p : arm_poses(safe, frames, kinematics, file, window)) out.shots.push_back({p.t, tool_camera(p)});
    return out;
  }
  for (const TipSample& s : tip_samples(safe, frames, file, window))
    out.shots.push_back({s.t, tip_camera(s.position, s.velocity)});
  return out;
}

std::size_t EndoscopeFigure::frames_showing_envelope() const {
  return static_cast<std::size_t>(
      std::count_if(envelope_pixels.begin(), envelope_pixels.end(), [](std::size_t n) { return n > 0; }));
}

EndoscopeFigure plot_endoscope(const TriangleMesh& mesh, const std::vector<SuperEllipsoid>& envelope,
                               const std::vector<EndoscopeShot>& shots, RenderViewOptions view,
                               EndoscopeStripOptions strip, const std::function<void(std::size_t)>& on_frame) {
  const double pixels = static_cast<double>(shots.size()) * view.width * view.height;
  if (!(pixels <= kMaxEndoscopePixels))
    throw std::invalid_argument("plot_endoscope: " + std::to_string(shots.size()) + " frames of " + std::to_string(view.width) +
                                " x " + std::to_string(view.height) + " are " + format_double(pixels) +
                                " pixels, more than the limit of " + format_double(kMaxEndoscopePixels) +
                                " (fewer or smaller frames)");
  if (view.palette_rgb.empty())
    for (std::size_t i = 0; i < envelope.size(); ++i) {
      const Color c = cluster_color(static_cast<int>(i));
      view.palette_rgb.insert(view.palette_rgb.end(), {c.r, c.g, c.b});
    }
  if (strip.envelope_colors.empty())
    for (std::size_t i = 0; i < envelope.size(); ++i) strip.envelope_colors.push_back(cluster_color(static_cast<int>(i)));
  EndoscopeFigure fig;
  std::vector<std::string> labels;
  for (const EndoscopeShot& s : shots) {
    const RenderedView v = render_view(mesh, envelope, s.camera, view);
    fig.frames.push_back(Image{v.width, v.height, v.bgr});
    fig.envelope_pixels.push_back(v.envelope_pixels);
    fig.blade_pixels.push_back(v.blade_pixels);
    labels.push_back("t = " + format_double(std::round(s.t * 1000.0) / 1000.0) + " s");
    if (on_frame) on_frame(fig.frames.size() - 1);
  }
  static_cast<Figure&>(fig) = plot_endoscope_strip(fig.frames, labels, strip);
  return fig;
}

std::optional<std::string> encode_endoscope_video(const std::vector<Image>& frames, double fps) {
  check_frames(frames, "encode_endoscope_video");
  // OpenCV writes only to a named file: a private temporary, read back and removed.
  namespace fs = std::filesystem;
  std::string tmpl = (fs::temp_directory_path() / "fg-video-XXXXXX.avi").string();
  std::vector<char> name(tmpl.begin(), tmpl.end());
  name.push_back('\0');
  const int fd = ::mkstemps(name.data(), 4);
  if (fd < 0) throw InputError("endoscope video: cannot create a temporary file: " + std::string(std::strerror(errno)));
  ::close(fd);
  const std::string tmp(name.data());
  bool ok = false;
  {
    cv::VideoWriter w;
    if (w.open(tmp, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps, {frames[0].width, frames[0].height}, true) &&
        w.isOpened()) {
      for (const Image& f : frames) w.write(as_mat(f));
      ok = true;
    }
  }
  std::optional<std::string> bytes;
  if (ok) {
    try {
      bytes = read_all(tmp);
    } catch (...) {
      ::unlink(tmp.c_str());
      throw;
    }
  }
  ::unlink(tmp.c_str());
  return bytes;
}

bool write_endoscope_video(const std::vector<Image>& frames, const std::string& path, double fps,
                           const std::vector<std::string>& inputs) {
  if (path.empty() || path == "-") throw InputError("endoscope video: needs a file name (video cannot go to stdout)");
  const std::optional<std::string> bytes = encode_endoscope_video(frames, fps);
  if (!bytes) return false;
  write_atomic(path, [&](std::ostream& o) { o.write(bytes->data(), static_cast<std::streamsize>(bytes->size())); },
               inputs);
  return true;
}

}  // namespace fg
