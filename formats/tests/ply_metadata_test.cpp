#include "formats/ply_metadata.hpp"

#include <gtest/gtest.h>

#include <sstream>

#include "formats/error.hpp"
#include "formats/ply.hpp"

namespace {

using Lines = std::vector<std::string>;

std::string error_of(const Lines& comments) {
  try {
    fg::read_metadata(comments, "c.ply");
  } catch (const fg::InputError& e) {
    return e.what();
  }
  return "";
}

// The exact lines each sampler mode and fg-cluster have always written (bytes unchanged).
TEST(PlyMetadata, WritesTheLinesTheToolsWrite) {
  EXPECT_EQ(fg::write_metadata({.input_triangles = 0}), Lines{"fghocbf input triangles 0"});
  EXPECT_EQ(fg::write_metadata({.sampler = "uniform", .sampler_seed = 7, .points = 1000}),
            (Lines{"fghocbf sampler uniform seed 7", "fghocbf points 1000"}));
  EXPECT_EQ(fg::write_metadata({.sampler = "blue-noise", .sampler_seed = 1, .spacing = 0.002}),
            (Lines{"fghocbf sampler blue-noise seed 1", "fghocbf spacing 0.002"}));
  EXPECT_EQ(fg::write_metadata({.sampler = "cover", .sampler_seed = 1, .cover_spacing = 0.001,
                                .cover_radius = 0.0006}),
            (Lines{"fghocbf sampler cover seed 1", "fghocbf sampler cover spacing 0.001",
                   "fghocbf cover_radius 6e-04"}));
  EXPECT_EQ(fg::write_metadata({.sampler = "estimated-normals", .sampler_seed = 3, .knn = 16}),
            (Lines{"fghocbf sampler estimated-normals seed 3", "fghocbf knn 16"}));
  EXPECT_EQ(fg::write_metadata({.sampler = "given-normals", .sampler_seed = 1}), Lines{"fghocbf sampler given-normals seed 1"});
  EXPECT_EQ(fg::write_metadata({.sampler = "mesh-vertices", .max_edge = 0.002, .faces = 12}),
            (Lines{"fghocbf sampler mesh-vertices max_edge 0.002", "fghocbf faces 12"}));
  EXPECT_EQ(fg::write_metadata({.smooth_normals = true}), Lines{"fghocbf normals smooth"});
  EXPECT_TRUE(fg::write_metadata({}).empty());

  fg::ClusterMetadata c{.k = 6, .alpha = 0.37, .seed = 1, .normals = "oriented"};
  EXPECT_EQ(fg::write_metadata({.cluster = c}), Lines{"fghocbf cluster k 6 alpha 0.37 seed 1 normals oriented"});
  c.search = fg::ClusterMetadata::Search{.evaluations = 16, .volume = 4.1e-5, .method = "brent", .objective = "fast",
                                         .rerank = 3};
  EXPECT_EQ(fg::write_metadata({.cluster = c}),
            Lines{"fghocbf cluster k 6 alpha 0.37 seed 1 normals oriented evaluations 16 volume 4.1e-05 search brent "
                  "objective fast rerank 3"});
  c.alpha.reset();
  c.parts = 2, c.part_alphas = "0.1,0.2";
  c.search->rerank.reset(), c.search->objective = "full";
  EXPECT_EQ(fg::write_metadata({.cluster = c}),
            Lines{"fghocbf cluster k 6 seed 1 normals oriented parts 2 alphas 0.1,0.2 evaluations 16 volume 4.1e-05 "
                  "search brent objective full"});
}

TEST(PlyMetadata, ReadsBackWhatItWrites) {
  fg::CloudMetadata m{.input_triangles = 40, .sampler = "cover", .sampler_seed = 9, .cover_spacing = 0.001,
                      .cover_radius = 0.0006, .smooth_normals = true};
  m.cluster = fg::ClusterMetadata{.k = 4, .alpha = 0.25, .seed = 9, .normals = "unoriented", .parts = 3,
                                  .part_alphas = "0.25,0.25,0.25"};
  m.cluster->search = fg::ClusterMetadata::Search{.evaluations = 8, .volume = 1e-6, .method = "ga", .objective = "full"};
  Lines lines = {"some other comment"};
  fg::append_metadata(lines, m);
  const fg::CloudMetadata r = fg::read_metadata(lines, "c.ply");
  EXPECT_EQ(fg::write_metadata(r), fg::write_metadata(m));
  EXPECT_EQ(r.sampler, "cover");
  EXPECT_EQ(r.cover_spacing, 0.001);
  EXPECT_EQ(r.cover_radius, 0.0006);
  ASSERT_TRUE(r.cluster && r.cluster->search);
  EXPECT_EQ(r.cluster->parts, 3);
  EXPECT_EQ(r.cluster->search->method, "ga");

  const fg::CloudMetadata mesh = fg::read_metadata(
      fg::write_metadata({.input_triangles = 5, .sampler = "mesh-vertices", .max_edge = 0.004, .faces = 20}), "c.ply");
  EXPECT_EQ(mesh.max_edge, 0.004);
  EXPECT_EQ(mesh.faces, 20u);
  EXPECT_FALSE(mesh.sampler_seed);
  EXPECT_FALSE(mesh.cover_radius);
}

// Older cluster lines (before normals, search and objective were recorded) stay readable.
TEST(PlyMetadata, ReadsOldClusterLines) {
  const fg::CloudMetadata m =
      fg::read_metadata({"fghocbf cluster k 6 alpha 0.37 seed 2 evaluations 10 volume 1e-05", "fghocbf cover_radius 0"},
                        "c.ply");
  ASSERT_TRUE(m.cluster);
  EXPECT_EQ(m.cluster->k, 6);
  EXPECT_EQ(m.cluster->alpha, 0.37);
  EXPECT_EQ(m.cluster->seed, 2u);
  EXPECT_EQ(m.cluster->normals, "");
  EXPECT_FALSE(m.cluster->search);
  EXPECT_EQ(m.cover_radius, 0.0);
  EXPECT_FALSE(fg::read_metadata({"fghocbf example: a hand-made cloud", "k 6 alpha 0.3"}, "c.ply").cluster);
}

// The first line giving a key wins: a re-clustered cloud keeps the first cluster line's values, and
// a key missing there comes from the next cluster line (as fg-fit always read them).
TEST(PlyMetadata, FirstLineGivingAKeyWins) {
  const fg::CloudMetadata m = fg::read_metadata({"fghocbf cluster k 4 seed 1 normals oriented parts 2 alphas 0.1,0.2",
                                                 "fghocbf cluster k 6 alpha 0.5 seed 1 normals unoriented",
                                                 "fghocbf cover_radius 0.001", "fghocbf cover_radius 0.002"},
                                                "c.ply");
  EXPECT_EQ(m.cluster->k, 4);
  EXPECT_EQ(m.cluster->normals, "oriented");
  EXPECT_EQ(m.cluster->alpha, 0.5);
  EXPECT_EQ(m.cover_radius, 0.001);
}

TEST(PlyMetadata, ErrorsNameTheFileAndTheComment) {
  EXPECT_EQ(error_of({"fghocbf cover_radius -1"}), "c.ply: comment 'fghocbf cover_radius -1': cover_radius must be a number in [0, 1000] m");
  EXPECT_EQ(error_of({"fghocbf cover_radius x"}), "c.ply: comment 'fghocbf cover_radius x': cover_radius must be a number in [0, 1000] m");
  EXPECT_EQ(error_of({"fghocbf cover_radius 1e308"}), "c.ply: comment 'fghocbf cover_radius 1e308': cover_radius must be a number in [0, 1000] m");
  EXPECT_EQ(error_of({"fghocbf cover_radius \xff"}), "c.ply: comment 'fghocbf cover_radius \\xff': cover_radius must be a number in [0, 1000] m");
  EXPECT_EQ(error_of({"fghocbf cover_radius"}), "c.ply: comment 'fghocbf cover_radius': cover_radius must be a number in [0, 1000] m");
  EXPECT_EQ(error_of({"fghocbf cluster k 6 alpha abc"}), "c.ply: comment cluster alpha: not a number 'abc'");
  EXPECT_EQ(error_of({"fghocbf cluster k x seed y"}), "");  // provenance only: left unset
}

// Through a PLY file: the comment lines are the metadata, byte for byte.
TEST(PlyMetadata, SurvivesAPlyRoundTrip) {
  fg::PointCloud c;
  c.points = {{0, 0, 0}};
  c.normals = {{0, 0, 1}};
  fg::append_metadata(c.comments, {.sampler = "uniform", .sampler_seed = 1, .points = 1});
  std::stringstream s;
  fg::write_ply(s, c, {.encoding = fg::PlyEncoding::ascii});
  EXPECT_NE(s.str().find("comment fghocbf sampler uniform seed 1\ncomment fghocbf points 1\n"), std::string::npos);
  const fg::PointCloud r = fg::read_ply(s, "c.ply");
  EXPECT_EQ(fg::read_metadata(r.comments, "c.ply").points, 1u);
}

}  // namespace
