// fg-cluster: normal-weighted k-means (paper eqs. 5, 6) with the alpha search of Remark 1.
// Reads a PLY cloud with normals, writes it back with `int label`; every input comment is kept
// and `fghocbf cluster k K alpha A seed S normals M evaluations E volume V` is added. A face
// element (fg-sample --mesh-vertices) is written back unchanged; labels are on the vertices.
// A mesh cloud of several separate parts (a sector) is clustered part by part (--parts auto,
// cluster_components.hpp): the comment then reads `... parts P alphas a1,a2,...` and `alpha A`
// only when every part chose the same alpha. With --alpha search the comment ends
// `search S objective fast rerank R` (V is then the full fit's volume of the re-ranked winner),
// `objective fast` (--rerank 0: V is the proxy's) or `objective full`; after a re-ranking, one
// `fghocbf fit <digest> <shape>` line per cluster carries its full fit to fg-fit (fit_cache.hpp).
#include <cmath>
#include <string>

#include "cluster.hpp"
#include "envelope/fit/fit_cache.hpp"
#include "common/cli.hpp"
#include "formats/error.hpp"
#include "formats/io.hpp"
#include "formats/ply.hpp"
#include "formats/ply_metadata.hpp"

int main(int argc, char** argv) {
  CLI::App app{"fg-cluster: normal-weighted k-means of a PLY cloud (eqs. 5-6), alpha searched (Remark 1)",
               "fg-cluster"};
  fg::cli::Common common;
  fg::cli::add_common(app, common);
  fg::cli::add_seed(app, common);
  fg::cluster_tool::Flags f;
  fg::cluster_tool::add_flags(app, f);
  return fg::cli::run(app, argc, argv, [&] {
    const std::string name = fg::display_name(f.input);
    fg::PointCloud cloud = fg::read_ply(f.input);
    if (cloud.size() == 0) throw fg::InputError(name + ": element vertex: the cloud is empty");
    const fg::ClusterCloudOptions o = fg::cluster_tool::options(cloud, f, common.seed, name);
    const fg::ClusterCloudResult c = fg::cluster_tool::cluster(cloud, o, name);
    std::string part_alphas;
    for (std::size_t i = 0; i < c.part_alphas.size(); ++i) part_alphas += (i ? "," : "") + fg::format_double(c.part_alphas[i]);
    cloud.labels = c.km.labels;
    fg::ClusterMetadata meta{.k = c.k, .seed = common.seed, .normals = f.normals_s};
    if (!std::isnan(c.alpha)) meta.alpha = c.alpha;
    if (c.parts > 1) meta.parts = c.parts, meta.part_alphas = part_alphas;
    if (o.area_weights) meta.weights = "area";
    if (!o.alpha) {
      const bool fast = o.search.objective == fg::AlphaObjective::fast && o.search.fit.fit.method == fg::FitMethod::optimal;
      meta.search = fg::ClusterMetadata::Search{.evaluations = c.evaluations, .volume = c.volume, .method = f.search_s,
                                                .objective = fast ? "fast" : "full"};
      if (fast && o.search.rerank > 0) meta.search->rerank = o.search.rerank;
    }
    fg::append_metadata(cloud.comments, {.cluster = meta});
    // The search's full fit of these clusters, for fg-fit to take instead of refitting them
    // (fit_cache.hpp); lines of an earlier clustering of the same cloud are dropped.
    std::erase_if(cloud.comments, [](const std::string& l) { return l.rfind("fghocbf fit ", 0) == 0; });
    for (const auto& k : c.fitted) cloud.comments.push_back(fg::known_fit_comment(k));
    std::string alphas_txt;
    for (std::size_t i = 0; i < c.part_alphas.size(); ++i) alphas_txt += (i ? "," : "") + fg::cli::num(c.part_alphas[i]);
    fg::cli::info(name + ": K " + std::to_string(c.k) +
                  (c.parts > 1 ? " over " + std::to_string(c.parts) + " parts, alphas " + alphas_txt
                               : std::isnan(c.alpha) ? std::string() : ", alpha " + fg::cli::num(c.alpha)) +
                  (!o.alpha ? ", total volume " + fg::cli::qty(c.volume, "m^3") + " after " +
                                             std::to_string(c.evaluations) + " evaluations"
                                       : "") +
                  ", " + std::to_string(c.km.iterations) + " k-means iterations");
    fg::PlyWriteOptions w;
    if (f.ascii) w.encoding = fg::PlyEncoding::ascii;
    fg::write_ply(f.output, cloud, w, {f.input});
  });
}
