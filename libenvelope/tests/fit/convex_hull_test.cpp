#include "envelope/convex_hull.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "envelope/kmeans.hpp"

namespace {
using V = Eigen::Vector3d;

TEST(ConvexHull, ContainsTheMaximiserOfEveryDirection) {
  std::mt19937_64 g(5);
  auto u = [&] { return fg::uniform01(g()) - 0.5; };
  for (int t = 0; t < 20; ++t) {
    std::vector<V> P;
    for (int i = 0; i < 500; ++i) P.push_back(V(u(), 0.3 * u(), 0.05 * u()));
    const auto h = fg::convex_hull_vertices(P);
    ASSERT_TRUE(std::is_sorted(h.begin(), h.end()));
    for (int d = 0; d < 500; ++d) {  // brute force: the extreme point along d is a hull vertex
      const V dir = V(u(), u(), u()).normalized();
      int best = 0;
      for (int i = 1; i < 500; ++i)
        if (P[i].dot(dir) > P[best].dot(dir)) best = i;
      EXPECT_TRUE(std::binary_search(h.begin(), h.end(), best));
    }
  }
}

TEST(ConvexHull, CubeWithInteriorPoints) {
  std::vector<V> P;
  for (int i = 0; i < 8; ++i) P.push_back(V(i & 1, (i >> 1) & 1, (i >> 2) & 1));
  P.push_back(V(0.5, 0.5, 0.5));
  P.push_back(V(0.2, 0.3, 0.9));
  EXPECT_EQ(fg::convex_hull_vertices(P), (std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7}));
  EXPECT_THROW(fg::convex_hull_vertices({}), std::invalid_argument);
}

TEST(ConvexHull, CoplanarSetKeepsItsPolygon) {
  std::vector<V> P{V(0, 0, 0), V(1, 0, 0), V(1, 1, 0), V(0, 1, 0), V(0.5, 0.5, 0), V(0.2, 0.7, 0)};
  const auto h = fg::convex_hull_vertices(P);
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(std::binary_search(h.begin(), h.end(), i));
}
}  // namespace
