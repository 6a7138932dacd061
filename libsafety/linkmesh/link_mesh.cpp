#include "link_mesh.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/convex_hull_3.h>

#include <assimp/Importer.hpp>
#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <map>
#include <stdexcept>

namespace fg {

namespace {

void collect(const aiScene* scene, const aiNode* node, const aiMatrix4x4& parent, LinkMesh& out,
             std::map<std::array<double, 3>, int>& index) {
  const aiMatrix4x4 M = parent * node->mTransformation;
  for (unsigned m = 0; m < node->mNumMeshes; ++m) {
    const aiMesh* am = scene->mMeshes[node->mMeshes[m]];
    std::vector<int> id(am->mNumVertices);
    for (unsigned v = 0; v < am->mNumVertices; ++v) {
      const aiVector3D p = M * am->mVertices[v];
      const std::array<double, 3> key{p.x, p.y, p.z};
      auto [it, inserted] = index.emplace(key, static_cast<int>(out.vertices.size()));
      if (inserted) out.vertices.emplace_back(key[0], key[1], key[2]);
      id[v] = it->second;
    }
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      const aiFace& face = am->mFaces[f];
      if (face.mNumIndices == 3)
        out.triangles.push_back({id[face.mIndices[0]], id[face.mIndices[1]], id[face.mIndices[2]]});
    }
  }
  for (unsigned c = 0; c < node->mNumChildren; ++c) collect(scene, node->mChildren[c], M, out, index);
}

}  // namespace

LinkMesh read_link_mesh(const std::string& path) {
  Assimp::Importer imp;
  imp.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  const aiScene* scene = imp.ReadFile(path, aiProcess_Triangulate);
  if (!scene || !scene->mRootNode) throw std::runtime_error(path + ": " + imp.GetErrorString());
  LinkMesh out;
  std::map<std::array<double, 3>, int> index;
  collect(scene, scene->mRootNode, aiMatrix4x4(), out, index);
  if (out.triangles.empty()) throw std::runtime_error(path + ": no triangles");
  return out;
}

double convex_hull_volume(const std::vector<Eigen::Vector3d>& points) {
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  using Point = K::Point_3;
  if (points.size() < 4) return 0.0;
  std::vector<Point> P;
  P.reserve(points.size());
  for (const auto& p : points) P.emplace_back(p.x(), p.y(), p.z());
  CGAL::Surface_mesh<Point> hull;
  CGAL::convex_hull_3(P.begin(), P.end(), hull);
  if (hull.number_of_faces() == 0) return 0.0;
  const Point o = *hull.points().begin();
  double vol = 0.0;
  for (auto f : hull.faces()) {
    std::vector<Point> c;
    for (auto v : CGAL::vertices_around_face(hull.halfedge(f), hull)) c.push_back(hull.point(v));
    for (std::size_t i = 1; i + 1 < c.size(); ++i) vol += CGAL::volume(o, c[0], c[i], c[i + 1]);
  }
  return std::abs(vol);
}

}  // namespace fg
