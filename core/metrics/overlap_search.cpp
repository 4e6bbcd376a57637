#include "metrics/overlap_search.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>
#include <numeric>
#include <utility>
#include <vector>

namespace unfold::metrics_detail {
namespace {

constexpr std::size_t kLeafSize = 4;

struct Box {
  double x0 = std::numeric_limits<double>::infinity(), y0 = x0;
  double x1 = -std::numeric_limits<double>::infinity(), y1 = x1;
  void grow(const Box& b) {
    x0 = std::min(x0, b.x0), y0 = std::min(y0, b.y0), x1 = std::max(x1, b.x1), y1 = std::max(y1, b.y1);
  }
  bool empty() const { return !(x0 <= x1); }
  double area() const { return (x1 - x0) * (y1 - y0); }
};

//! Strict: boxes that only touch cannot hold an overlapping pair (the exact test needs more than tol).
bool boxes_overlap(const Box& a, const Box& b) {
  return std::min(a.x1, b.x1) - std::max(a.x0, b.x0) > 0 && std::min(a.y1, b.y1) - std::max(a.y0, b.y0) > 0;
}

Box box_of(const UvCorners& t) {
  Box b;
  for (const auto& p : t) b.grow(Box{p.x(), p.y(), p.x(), p.y()});
  return b;
}

std::uint32_t spread_bits(std::uint32_t v) {
  v &= 0xFFFF;
  v = (v | (v << 8)) & 0x00FF00FF;
  v = (v | (v << 4)) & 0x0F0F0F0F;
  v = (v | (v << 2)) & 0x33333333;
  v = (v | (v << 1)) & 0x55555555;
  return v;
}

//! Triangle order along a Morton curve of the centroids (ties by index: deterministic).
std::vector<std::uint32_t> morton_order(std::span<const UvCorners> tris, const Box& all) {
  const double sx = all.x1 > all.x0 ? 65535.0 / (all.x1 - all.x0) : 0.0;
  const double sy = all.y1 > all.y0 ? 65535.0 / (all.y1 - all.y0) : 0.0;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> keys(tris.size());
  for (std::size_t i = 0; i < tris.size(); ++i) {
    const Eigen::Vector2d c = (tris[i][0] + tris[i][1] + tris[i][2]) / 3.0;
    const auto q = [](double v) { return static_cast<std::uint32_t>(std::clamp(v, 0.0, 65535.0)); };
    keys[i] = {spread_bits(q((c.x() - all.x0) * sx)) | (spread_bits(q((c.y() - all.y0) * sy)) << 1),
               static_cast<std::uint32_t>(i)};
  }
  std::sort(keys.begin(), keys.end());
  std::vector<std::uint32_t> order(tris.size());
  for (std::size_t i = 0; i < keys.size(); ++i) order[i] = keys[i].second;
  return order;
}

class Search {
 public:
  Search(std::span<const UvCorners> tris, const OverlapSearchOptions& options, const RunContext* run)
      : options_(options), run_(run) {
    Box all;
    for (const auto& t : tris) all.grow(box_of(t));
    const auto order = morton_order(tris, all);
    tris_.reserve(tris.size());
    boxes_.reserve(tris.size());
    for (auto i : order) tris_.push_back(tris[i]), boxes_.push_back(box_of(tris[i]));
    leaves_ = std::bit_ceil((tris_.size() + kLeafSize - 1) / kLeafSize);
    nodes_.assign(2 * leaves_, Box{});
    for (std::size_t i = 0; i < tris_.size(); ++i) nodes_[leaves_ + i / kLeafSize].grow(boxes_[i]);
    for (std::size_t n = leaves_ - 1; n >= 1; --n) {
      nodes_[n] = nodes_[2 * n];
      nodes_[n].grow(nodes_[2 * n + 1]);
    }
  }

  Result<OverlapSearchResult> run() {
    std::vector<std::pair<std::size_t, std::size_t>> stack{{1, 1}};
    std::uint64_t steps = 0;
    while (!stack.empty() && !done()) {
      if (run_ && (++steps & 0xFFFF) == 0) UNFOLD_RETURN_IF_ERROR(run_->check());
      const auto [a, b] = stack.back();
      stack.pop_back();
      if (a == b) {
        if (nodes_[a].empty()) continue;
        if (a >= leaves_) {
          leaf_self(a);
        } else {
          stack.push_back({2 * a, 2 * a + 1});
          stack.push_back({2 * a + 1, 2 * a + 1});
          stack.push_back({2 * a, 2 * a});
        }
        continue;
      }
      if (!boxes_overlap(nodes_[a], nodes_[b])) continue;
      const bool a_leaf = a >= leaves_, b_leaf = b >= leaves_;
      if (a_leaf && b_leaf) {
        leaf_pair(a, b);
      } else if (!a_leaf && (b_leaf || nodes_[a].area() >= nodes_[b].area())) {
        stack.push_back({2 * a + 1, b});
        stack.push_back({2 * a, b});
      } else {
        stack.push_back({a, 2 * b + 1});
        stack.push_back({a, 2 * b});
      }
    }
    return result_;
  }

 private:
  bool done() const { return result_.truncated || (options_.stop_at_first && result_.pairs > 0); }

  std::pair<std::size_t, std::size_t> range(std::size_t leaf) const {
    const std::size_t s = (leaf - leaves_) * kLeafSize;
    return {std::min(s, tris_.size()), std::min(s + kLeafSize, tris_.size())};
  }

  void leaf_self(std::size_t leaf) {
    const auto [s, e] = range(leaf);
    for (std::size_t i = s; i < e; ++i)
      for (std::size_t j = i + 1; j < e; ++j) test(i, j);
  }

  void leaf_pair(std::size_t a, std::size_t b) {
    const auto [sa, ea] = range(a);
    const auto [sb, eb] = range(b);
    for (std::size_t i = sa; i < ea; ++i)
      for (std::size_t j = sb; j < eb; ++j) test(i, j);
  }

  void test(std::size_t i, std::size_t j) {
    if (done() || !boxes_overlap(boxes_[i], boxes_[j])) return;
    if (result_.tests >= options_.max_tests) {
      result_.truncated = true;
      return;
    }
    ++result_.tests;
    if (uv_triangles_overlap(tris_[i], tris_[j])) ++result_.pairs;
  }

  OverlapSearchOptions options_;
  const RunContext* run_;
  std::vector<UvCorners> tris_;  //!< in Morton order
  std::vector<Box> boxes_;
  std::vector<Box> nodes_;  //!< implicit complete binary tree: root 1, children 2n and 2n+1
  std::size_t leaves_ = 1;
  OverlapSearchResult result_;
};

}  // namespace

Result<OverlapSearchResult> find_overlapping_pairs(std::span<const UvCorners> triangles,
                                                   const OverlapSearchOptions& options,
                                                   const RunContext* run) {
  if (triangles.size() < 2) return OverlapSearchResult{};
  return Search(triangles, options, run).run();
}

}  // namespace unfold::metrics_detail
