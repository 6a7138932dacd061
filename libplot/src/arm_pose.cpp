#include "plot/arm_pose.hpp"

#include <cmath>
#include <stdexcept>

#include "formats/error.hpp"
#include "formats/io.hpp"
#include "plot/plot_image.hpp"

namespace fg {
namespace {
std::string row_name(const std::string& file, std::size_t r) { return file + ": row " + std::to_string(r + 1); }
}  // namespace

std::vector<std::size_t> frame_rows(std::size_t n, int frames) {
  if (frames < 1) throw std::invalid_argument("frame_rows: frames must be >= 1, got " + std::to_string(frames));
  if (n == 0) throw std::invalid_argument("frame_rows: no rows");
  std::vector<std::size_t> out;
  for (int i = 0; i < frames; ++i)
    out.push_back(frames == 1 ? (n - 1) / 2
                              : static_cast<std::size_t>(std::lround(static_cast<double>(i) * (n - 1) / (frames - 1))));
  return out;
}

std::vector<std::size_t> frame_rows(const Table& safe, int frames, const TimeWindow& window, const std::string& file) {
  if (frames < 1) throw std::invalid_argument("frame_rows: frames must be >= 1, got " + std::to_string(frames));
  if (!(window.from <= window.to)) throw std::invalid_argument("frame_rows: the window's from is after its to");
  const int it = safe.column("t");
  if (it < 0) throw InputError(file + ": header: missing column 't'");
  std::size_t first = safe.rows.size(), last = 0;
  for (std::size_t r = 0; r < safe.rows.size(); ++r) {
    if (static_cast<std::size_t>(it) >= safe.rows[r].size()) throw InputError(row_name(file, r) + ": wrong field count");
    const double t = safe.rows[r][static_cast<std::size_t>(it)];
    if (t >= window.from && t <= window.to) {
      first = std::min(first, r);
      last = r;
    }
  }
  if (first == safe.rows.size())
    throw InputError(file + ": no row with t in [" + format_double(window.from) + ", " + format_double(window.to) + "] s");
  std::vector<std::size_t> rows = frame_rows(last - first + 1, frames);
  for (std::size_t& r : rows) r += first;
  return rows;
}

int joint_columns(const Table& safe) {
  int n = 0;
  while (safe.column("q" + std::to_string(n + 1)) >= 0) ++n;
  return n;
}

std::vector<ArmPose> arm_poses(const Table& safe, int frames, const ArmKinematics& kinematics,
                               const std::string& file, const TimeWindow& window, double tip_tolerance) {
  if (!kinematics) throw std::invalid_argument("arm_poses: no kinematics given");
  if (frames < 1) throw std::invalid_argument("arm_poses: frames must be >= 1, got " + std::to_string(frames));
  for (const char* c : {"t", "x", "y", "z"})
    if (safe.column(c) < 0) throw InputError(file + ": header: missing column '" + c + "'");
  const int nq = joint_columns(safe);
  if (nq == 0) throw InputError(file + ": header: no joint columns q1, q2, ... (the arm needs a Franka run's output)");
  if (safe.rows.empty()) throw InputError(file + ": no rows");
  const int it = safe.column("t"), ix = safe.column("x"), iy = safe.column("y"), iz = safe.column("z");
  const int ih = safe.column("h_body_min"), ib = safe.column("body");
  std::vector<ArmPose> out;
  for (const std::size_t r : frame_rows(safe, frames, window, file)) {
    const std::vector<double>& row = safe.rows[r];
    if (row.size() != safe.columns.size()) throw InputError(row_name(file, r) + ": wrong field count");
    std::vector<double> q;
    for (int j = 0; j < nq; ++j) q.push_back(row[safe.column("q" + std::to_string(j + 1))]);
    for (int c : {it, ix, iy, iz})
      if (!std::isfinite(row[c])) throw InputError(row_name(file, r) + ": " + safe.columns[c] + " is not finite");
    for (int j = 0; j < nq; ++j)
      if (!(std::abs(q[j]) <= 100.0))
        throw InputError(row_name(file, r) + ": q" + std::to_string(j + 1) + " = " + format_double(q[j]) +
                         " rad is not a joint angle");
    ArmPose p;
    p.t = row[it];
    p.row = r;
    kinematics(q, p);
    const Eigen::Vector3d xyz(row[ix], row[iy], row[iz]);
    const double miss = (p.tip - xyz).norm();
    if (!(miss <= tip_tolerance))
      throw InputError(row_name(file, r) + ": the tool tip from q is " + format_double(miss) +
                       " m from x,y,z: a different tool than the run's (its --tool-length?)");
    if (ih >= 0) p.h_body_min = row[ih];
    if (ib >= 0 && std::isfinite(row[ib]) && row[ib] >= 0 && row[ib] < 1e6) p.nearest_body = static_cast<int>(row[ib]);
    for (const Capsule& c : p.bodies) check_plot_range({c.a, c.b}, row_name(file, r) + ": " + c.name + " end");
    out.push_back(std::move(p));
  }
  return out;
}

std::vector<Eigen::Vector3d> tip_path(const Table& safe, const std::string& file) {
  for (const char* c : {"x", "y", "z"})
    if (safe.column(c) < 0) throw InputError(file + ": header: missing column '" + c + "'");
  if (safe.rows.empty()) throw InputError(file + ": no rows");
  const int ix = safe.column("x"), iy = safe.column("y"), iz = safe.column("z");
  std::vector<Eigen::Vector3d> out;
  out.reserve(safe.rows.size());
  for (std::size_t r = 0; r < safe.rows.size(); ++r) {
    if (safe.rows[r].size() != safe.columns.size()) throw InputError(row_name(file, r) + ": wrong field count");
    out.emplace_back(safe.rows[r][ix], safe.rows[r][iy], safe.rows[r][iz]);
  }
  check_plot_range(out, file + ": row");
  return out;
}

}  // namespace fg
