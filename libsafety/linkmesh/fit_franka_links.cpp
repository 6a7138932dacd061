// fit_franka_links: fits the guarded capsules of the Franka's links 1-7 to their meshes
// (fit_link_capsules.hpp) and prints them, as the table of libsafety/src/franka_bodies.cpp
// (--table) or as the trade-off between capsule count and added volume (--sweep).
//
//   fit_franka_links --meshes testdata/franka/meshes --capsules 1,2,2,2,2,2,2 --table
//   fit_franka_links --meshes testdata/franka/meshes --sweep 3
//
// --capsules: the count per link 1..7 (one number: all links); --spacing: the union volume's
// grid (m, default 0.001). Output on stdout; exit 2 with one `error:` line on bad flags or an
// unreadable mesh. Deterministic: the same meshes give the same table.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "link_mesh.hpp"
#include "safety/fit_link_capsules.hpp"

namespace {

struct Options {
  std::string meshes;
  std::vector<int> capsules = std::vector<int>(7, 1);
  int sweep = 0;  // > 0: k = 1..sweep for every link
  bool table = false;
  double allowance = 1e-4, grid = 1e-4, spacing = 1e-3;
};

double number(const std::string& flag, const std::string& v) {
  std::size_t used = 0;
  double x = 0.0;
  try {
    x = std::stod(v, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != v.size() || !std::isfinite(x)) throw std::invalid_argument(flag + ": expected a number, got " + v);
  return x;
}

std::vector<int> parse_counts(const std::string& s) {
  std::vector<int> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const double k = number("--capsules", item);
    if (k != std::floor(k) || k < 1 || k > 8) throw std::invalid_argument("--capsules: expected 1..8, got " + item);
    out.push_back(static_cast<int>(k));
  }
  if (out.size() == 1) out.assign(7, out[0]);
  if (out.size() != 7) throw std::invalid_argument("--capsules: expected 1 or 7 counts, got " + std::to_string(out.size()));
  return out;
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument(a + ": missing value");
      return argv[++i];
    };
    if (a == "--meshes") o.meshes = value();
    else if (a == "--capsules") o.capsules = parse_counts(value());
    else if (a == "--sweep") {
      const double k = number(a, value());
      if (k != std::floor(k) || k < 1 || k > 8) throw std::invalid_argument("--sweep: expected 1..8");
      o.sweep = static_cast<int>(k);
    }
    else if (a == "--table") o.table = true;
    else if (a == "--spacing") o.spacing = number(a, value());
    else throw std::invalid_argument("unknown argument " + a);
  }
  if (o.meshes.empty()) throw std::invalid_argument("--meshes DIR is required");
  if (!(o.spacing > 0.0)) throw std::invalid_argument("--spacing: expected > 0");
  return o;
}

fg::CapsuleFitResult fit(const fg::LinkMesh& m, int k, const Options& o) {
  fg::CapsuleFitOptions fo;
  fo.capsules = k;
  fo.allowance = o.allowance;
  fo.grid = o.grid;
  return fg::fit_link_capsules(m.vertices, m.triangles, fo);
}

void run(const Options& o) {
  std::vector<fg::LinkMesh> meshes;
  for (int link = 1; link <= 7; ++link)
    meshes.push_back(fg::read_link_mesh(o.meshes + "/visual/link" + std::to_string(link) + ".dae"));
  if (o.sweep > 0) {
    std::printf("link  k  union_cm3  hull_cm3  added  sum_cm3\n");
    for (int link = 1; link <= 7; ++link) {
      const double hull = fg::convex_hull_volume(meshes[link - 1].vertices);
      for (int k = 1; k <= o.sweep; ++k) {
        const fg::CapsuleFitResult r = fit(meshes[link - 1], k, o);
        const double u = fg::capsule_union_volume(r.capsules, o.spacing);
        std::printf("%4d %2d %10.1f %9.1f %6.3f %8.1f\n", link, k, u * 1e6, hull * 1e6, u / hull - 1.0,
                    r.volume_sum * 1e6);
        std::fflush(stdout);
      }
    }
  }
  if (o.table) {
    for (int link = 1; link <= 7; ++link) {
      const int k = o.capsules[link - 1];
      const fg::CapsuleFitResult r = fit(meshes[link - 1], k, o);
      for (int c = 0; c < k; ++c) {
        fg::LinkCapsule cap = r.capsules[c];
        cap.a += Eigen::Vector3d::Zero();  // -0 prints as 0
        cap.b += Eigen::Vector3d::Zero();
        const std::string name = "link" + std::to_string(link) + (k > 1 ? std::string(1, char('a' + c)) : "");
        std::printf("      {\"%s\", %d, V(%.4f, %.4f, %.4f), V(%.4f, %.4f, %.4f), %.4f},\n", name.c_str(), link,
                    cap.a.x(), cap.a.y(), cap.a.z(), cap.b.x(), cap.b.y(), cap.b.z(), cap.radius);
      }
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  try {
    run(parse(argc, argv));
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
}
