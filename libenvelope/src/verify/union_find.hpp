// The union-find of the verify part (coverage regions, free-space blades): path halving.
#pragma once
#include <algorithm>
#include <cstddef>
#include <numeric>
#include <vector>

namespace fg {

struct UnionFind {
  std::vector<std::size_t> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), std::size_t(0)); }
  std::size_t find(std::size_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  // Joins the sets of a and b; the smaller root stays the root (a set's root is its least member).
  void unite(std::size_t a, std::size_t b) {
    a = find(a), b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
  // Joins a's set under b's root (callers that key results on roots keep this order).
  void attach(std::size_t a, std::size_t b) { parent[find(a)] = find(b); }
};

}  // namespace fg
