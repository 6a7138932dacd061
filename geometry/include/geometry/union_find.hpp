// One union-find for the project (mesh components in triangle_mesh.cpp; coverage regions and
// free-space blades in libenvelope's verify): path halving; the smaller root stays the root, so
// a set's root is its least member. Index: the element index type (std::uint32_t for large
// meshes, std::size_t elsewhere).
#pragma once
#include <algorithm>
#include <cstddef>
#include <numeric>
#include <vector>

namespace fg {

template <class Index>
struct BasicUnionFind {
  std::vector<Index> parent;
  explicit BasicUnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), Index(0)); }
  Index find(Index x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  // Joins the sets of a and b; the smaller root stays the root.
  void unite(Index a, Index b) {
    a = find(a), b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
  // Joins a's set under b's root (callers that key results on roots keep this order).
  void attach(Index a, Index b) { parent[find(a)] = find(b); }
};

using UnionFind = BasicUnionFind<std::size_t>;

}  // namespace fg
