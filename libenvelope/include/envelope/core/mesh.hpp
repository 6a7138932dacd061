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

// Reads any format assimp reads (STL, OBJ, PLY, OFF, glTF, ...). path "-" reads stdin (format
// sniffed from content). Triangulates, merges identical vertices, drops degenerate triangles.
// Throws InputError with the file name for unreadable/empty meshes.
TriangleMesh load_mesh(const std::string& path, const MeshLoadOptions& opt = {});
TriangleMesh load_mesh_from_memory(const std::string& bytes, const std::string& name,
                                   const MeshLoadOptions& opt = {});

// What load_mesh does before assimp, alone (tests, fuzzing): STL and PLY bytes are read by our
// own readers and welded; any other bytes get the pre-check assimp's input gets (line length,
// OBJ face corners) and, when they pass, an empty mesh. Never calls assimp. Throws InputError.
TriangleMesh read_mesh_without_assimp(const std::string& bytes, const std::string& name,
                                      const MeshLoadOptions& opt = {});

// Writes STL (binary), OBJ, PLY or glTF/GLB chosen by the extension of path (or `format`
// as an assimp export id: "stlb", "obj", "plyb", "glb2"); "-" writes to stdout (format needed).
// Refuses (InputError) to write over any of `inputs` (formats/io.hpp OutputSet).
void save_mesh(const TriangleMesh& mesh, const std::string& path, const std::string& format = "",
               const std::vector<std::string>& inputs = {});
// The same bytes as a writer for an OutputSet, so a mesh commits together with a run's other
// outputs; the export runs (and may throw) here, before anything is written.
std::function<void(std::ostream&)> mesh_writer(const TriangleMesh& mesh, const std::string& path,
                                               const std::string& format = "");

}  // namespace fg
