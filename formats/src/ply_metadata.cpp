#include "formats/ply_metadata.hpp"

#include <charconv>
#include <cmath>
#include <sstream>

#include "formats/error.hpp"
#include "formats/io.hpp"

namespace fg {
namespace {

std::vector<std::string> words(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> w;
  for (std::string s; in >> s;) w.push_back(s);
  return w;
}

template <class Int>
std::optional<Int> parse_int(const std::string& s) {
  Int v{};
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size()) return std::nullopt;
  return v;
}

// The lines `fghocbf <first> ...`, split into words.
std::vector<std::vector<std::string>> lines_of(const std::vector<std::vector<std::string>>& all,
                                               const std::string& first) {
  std::vector<std::vector<std::string>> out;
  for (const auto& w : all)
    if (w.size() >= 2 && w[0] == "fghocbf" && w[1] == first) out.push_back(w);
  return out;
}

// The word after `key` in the first of lines holding the word key (nullopt if that line ends there).
std::optional<std::string> word_after(const std::vector<std::vector<std::string>>& lines, const std::string& key,
                                      std::size_t from = 2) {
  for (const auto& w : lines)
    for (std::size_t i = from; i < w.size(); ++i)
      if (w[i] == key) return i + 1 < w.size() ? std::optional<std::string>(w[i + 1]) : std::nullopt;
  return std::nullopt;
}

template <class Int>
std::optional<Int> int_after(const std::vector<std::vector<std::string>>& lines, const std::string& key,
                             std::size_t from = 2) {
  const auto s = word_after(lines, key, from);
  return s ? parse_int<Int>(*s) : std::nullopt;
}

std::optional<double> double_after(const std::vector<std::vector<std::string>>& lines, const std::string& key,
                                   std::size_t from = 2) {
  const auto s = word_after(lines, key, from);
  return s ? parse_double(*s) : std::nullopt;
}

std::string cluster_line(const ClusterMetadata& c) {
  std::string line = "fghocbf cluster k " + std::to_string(c.k);
  if (c.alpha) line += " alpha " + format_double(*c.alpha);
  line += " seed " + std::to_string(c.seed) + " normals " + c.normals;
  if (c.parts) line += " parts " + std::to_string(*c.parts) + " alphas " + c.part_alphas;
  if (!c.weights.empty()) line += " weights " + c.weights;
  if (c.search) {
    const ClusterMetadata::Search& s = *c.search;
    line += " evaluations " + std::to_string(s.evaluations) + " volume " + format_double(s.volume) + " search " +
            s.method + " objective " + s.objective;
    if (s.rerank) line += " rerank " + std::to_string(*s.rerank);
  }
  return line;
}

std::optional<ClusterMetadata> read_cluster(const std::vector<std::vector<std::string>>& all,
                                            const std::string& name) {
  const auto lines = lines_of(all, "cluster");
  if (lines.empty()) return std::nullopt;
  ClusterMetadata c;
  c.k = int_after<int>(lines, "k").value_or(0);
  if (const auto a = word_after(lines, "alpha")) c.alpha = parse_finite(*a, name + ": comment cluster alpha");
  c.seed = int_after<std::uint64_t>(lines, "seed").value_or(1);
  c.normals = word_after(lines, "normals").value_or("");
  c.parts = int_after<int>(lines, "parts");
  c.part_alphas = word_after(lines, "alphas").value_or("");
  c.weights = word_after(lines, "weights").value_or("");
  if (const auto m = word_after(lines, "search")) {
    ClusterMetadata::Search s;
    s.method = *m;
    s.evaluations = int_after<int>(lines, "evaluations").value_or(0);
    s.volume = double_after(lines, "volume").value_or(0.0);
    s.objective = word_after(lines, "objective").value_or("");
    s.rerank = int_after<int>(lines, "rerank");
    c.search = s;
  }
  return c;
}

}  // namespace

std::vector<std::string> write_metadata(const CloudMetadata& m) {
  std::vector<std::string> out;
  const std::string f = "fghocbf ";
  if (m.input_triangles) out.push_back(f + "input triangles " + std::to_string(*m.input_triangles));
  if (!m.sampler.empty()) {
    std::string line = f + "sampler " + m.sampler;
    if (m.sampler_seed) line += " seed " + std::to_string(*m.sampler_seed);
    if (m.max_edge) line += " max_edge " + format_double(*m.max_edge);
    out.push_back(line);
  }
  if (m.points) out.push_back(f + "points " + std::to_string(*m.points));
  if (m.spacing) out.push_back(f + "spacing " + format_double(*m.spacing));
  if (m.knn) out.push_back(f + "knn " + std::to_string(*m.knn));
  if (m.cover_spacing) out.push_back(f + "sampler cover spacing " + format_double(*m.cover_spacing));
  if (m.cover_radius) out.push_back(f + "cover_radius " + format_double(*m.cover_radius));
  if (m.faces) out.push_back(f + "faces " + std::to_string(*m.faces));
  if (m.smooth_normals) out.push_back(f + "normals smooth");
  if (m.cluster) out.push_back(cluster_line(*m.cluster));
  return out;
}

void append_metadata(std::vector<std::string>& comments, const CloudMetadata& m) {
  for (auto& line : write_metadata(m)) comments.push_back(std::move(line));
}

CloudMetadata read_metadata(const std::vector<std::string>& comments, const std::string& name) {
  std::vector<std::vector<std::string>> all;
  for (const auto& c : comments) all.push_back(words(c));
  CloudMetadata m;
  for (std::size_t i = 0; i < all.size(); ++i) {  // cover_radius: the first line, strictly
    const auto& w = all[i];
    if (w.size() < 2 || w[0] != "fghocbf" || w[1] != "cover_radius") continue;
    const std::optional<double> r = w.size() > 2 ? parse_double(w[2]) : std::nullopt;
    if (!r || *r < 0.0 || *r > kMaxCoverRadius)
      throw InputError(name + ": comment '" + printable(comments[i]) + "': cover_radius must be a number in [0, " +
                       format_double(kMaxCoverRadius) + "] m");
    m.cover_radius = r;
    break;
  }
  m.input_triangles = int_after<std::uint64_t>(lines_of(all, "input"), "triangles");
  const auto sampler = lines_of(all, "sampler");
  for (const auto& w : sampler) {  // the mode line (not `sampler cover spacing H`)
    if (w.size() < 3 || (w.size() > 3 && w[3] == "spacing")) continue;
    m.sampler = w[2];
    m.sampler_seed = int_after<std::uint64_t>({w}, "seed", 3);
    m.max_edge = double_after({w}, "max_edge", 3);
    break;
  }
  for (const auto& w : sampler)
    if (w.size() > 4 && w[3] == "spacing") {
      m.cover_spacing = parse_double(w[4]);
      break;
    }
  m.points = int_after<std::uint64_t>(lines_of(all, "points"), "points", 1);
  m.spacing = double_after(lines_of(all, "spacing"), "spacing", 1);
  m.knn = int_after<int>(lines_of(all, "knn"), "knn", 1);
  m.faces = int_after<std::uint64_t>(lines_of(all, "faces"), "faces", 1);
  for (const auto& w : lines_of(all, "normals"))
    if (w.size() > 2 && w[2] == "smooth") m.smooth_normals = true;
  m.cluster = read_cluster(all, name);
  return m;
}

}  // namespace fg
