// disc_boundary_loop: the boundary of a disc chart as one loop, and each way a chart fails to be a disc
// named in the error.
#include "param/chart_util.h"

#include <gtest/gtest.h>

#include <string>

namespace unfold {
namespace {

//! Two triangles of the unit square, counter-clockwise: 0 (0,0), 1 (1,0), 2 (1,1), 3 (0,1).
Chart square() {
  Chart chart;
  chart.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  chart.triangles = {{0, 1, 2}, {0, 2, 3}};
  return chart;
}

std::string why(const Chart& chart) {
  auto loop = param_detail::disc_boundary_loop(chart, "test");
  EXPECT_FALSE(loop);
  return loop ? std::string() : loop.error().message;
}

TEST(DiscBoundaryLoop, WalksTheBoundaryFromItsSmallestVertex) {
  Chart chart = square();
  chart.positions.insert(chart.positions.begin(), Eigen::Vector3d(9, 9, 9));  // an unused vertex 0
  for (Triangle& t : chart.triangles)
    for (VertexIndex& v : t) ++v;
  auto loop = param_detail::disc_boundary_loop(chart, "test");
  ASSERT_TRUE(loop) << loop.error().message;
  EXPECT_EQ(*loop, (std::vector<VertexIndex>{1, 2, 3, 4}));
}

TEST(DiscBoundaryLoop, NamesWhyAChartIsNoDisc) {
  Chart repeated = square();
  repeated.triangles.push_back({1, 1, 3});
  EXPECT_NE(why(repeated).find("repeats a vertex"), std::string::npos);

  Chart doubled = square();
  doubled.triangles.push_back({0, 1, 2});
  EXPECT_NE(why(doubled).find("non-manifold"), std::string::npos);

  Chart flipped = square();
  flipped.triangles[1] = {0, 3, 2};  // shares edge 0-2 in the same direction as the first
  EXPECT_NE(why(flipped).find("inconsistently oriented"), std::string::npos);

  Chart bowtie = square();  // a second square touching the first at vertex 2 only
  bowtie.positions.insert(bowtie.positions.end(), {{2, 1, 0}, {2, 2, 0}, {1, 2, 0}});
  bowtie.triangles.insert(bowtie.triangles.end(), {{2, 4, 5}, {2, 5, 6}});
  EXPECT_NE(why(bowtie).find("pinched"), std::string::npos);

  Chart apart = square();  // a second square away from the first
  apart.positions.insert(apart.positions.end(), {{5, 0, 0}, {6, 0, 0}, {6, 1, 0}, {5, 1, 0}});
  apart.triangles.insert(apart.triangles.end(), {{4, 5, 6}, {4, 6, 7}});
  EXPECT_NE(why(apart).find("more than one boundary loop"), std::string::npos);

  Chart out_of_range = square();
  out_of_range.triangles.push_back({0, 2, 7});
  auto loop = param_detail::disc_boundary_loop(out_of_range, "test");
  ASSERT_FALSE(loop);
  EXPECT_EQ(loop.error().code, Errc::invalid_argument);

  Chart closed;  // a tetrahedron
  closed.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  closed.triangles = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};
  EXPECT_NE(why(closed).find("no boundary"), std::string::npos);
}

}  // namespace
}  // namespace unfold
