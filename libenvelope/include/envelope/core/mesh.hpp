// Triangle meshes from and to files: loading through assimp, writing STL, OBJ, PLY, glTF.
// The mesh type and its topology are in geometry/triangle_mesh.hpp.
#pragma once
#include <functional>
#include <iosfwd>
#include <Eigen/Core>
#include <string>
#include <vector>

#include "geometry/triangle_mesh.hpp"

namespace fg {

struct MeshLoadOptions {
  double scale = 1.0;                                          // --scale (e.g. 0.001 for mm)
  Eigen::Matrix4d transform = Eigen::Matrix4d::Identity();     // --transform, applied after scale
};

// Largest |coordinate| of a mesh vertex after --scale and --transform, metres (an engine is a
// few metres; larger values are wrong units or corrupt files).
inline constexpr double kMaxMeshCoordinate = 1e6;

// Reads the formats of formats/README.md "Meshes", told apart by content (a known extension must
// agree with it): STL, PLY, OBJ and OFF by the project's own strict readers; glTF 2.0 / GLB and
// COLLADA through assimp after checks (nesting depth, lengths and counts against the file size,
// accessors within their buffers); every other format is refused by its signature. path "-"
// reads stdin. Polygons become fans; merges identical vertices, drops degenerate triangles.
// Throws InputError with the file name for unreadable, empty or out-of-range meshes.
TriangleMesh load_mesh(const std::string& path, const MeshLoadOptions& opt = {});
TriangleMesh load_mesh_from_memory(const std::string& bytes, const std::string& name,
                                   const MeshLoadOptions& opt = {});

// What load_mesh does without assimp (tests, fuzzing): STL, PLY, OBJ and OFF bytes are read by
// the project's readers and welded; glTF, GLB and COLLADA get the checks assimp's input gets and,
// when they pass, an empty mesh. Never calls assimp. Throws InputError.
TriangleMesh read_mesh_without_assimp(const std::string& bytes, const std::string& name,
                                      const MeshLoadOptions& opt = {});

// Writes STL (binary), OBJ, PLY, glTF (one file, the buffer embedded as a base64 data URI) or GLB,
// chosen by the extension of path (or `format`: an assimp export id "stlb", "plyb", "glb2", or
// "obj", "gltf"); "-" writes to stdout (format needed).
// Refuses (InputError) to write over any of `inputs` (formats/io.hpp OutputSet), and a mesh of
// more than kMaxSavedTriangles triangles.
void save_mesh(const TriangleMesh& mesh, const std::string& path, const std::string& format = "",
               const std::vector<std::string>& inputs = {});
// Largest mesh save_mesh and mesh_writer write: 3,000,000 triangles (150 MB as binary STL); assimp's
// exporters take about 290 bytes per triangle, so 4,000,000 peaked at 1.15 GB (fg-verify
// --export-level 7 of 12 super-ellipsoids) and 3,000,000 stay under 0.9 GB.
inline constexpr std::size_t kMaxSavedTriangles = 3'000'000;
// Throws InputError("<what>: <n> triangles, more than the limit of 3000000 of a written mesh")
// when `triangles` (an estimate made before building the mesh) exceeds kMaxSavedTriangles.
void check_saved_triangles(double triangles, const std::string& what);

// The same bytes as a writer for an OutputSet, so a mesh commits together with a run's other
// outputs; the export runs (and may throw) here, before anything is written.
std::function<void(std::ostream&)> mesh_writer(const TriangleMesh& mesh, const std::string& path,
                                               const std::string& format = "");

}  // namespace fg
