#include "param/block_matrix.h"

#include <algorithm>

namespace unfold::param_detail {
namespace {

//! Node pair of a block below the diagonal, ordered by its column (the lower node) then its row.
std::uint64_t pair_key(std::int64_t lo, std::int64_t hi) {
  return (static_cast<std::uint64_t>(lo) << 32) | static_cast<std::uint64_t>(hi);
}

}  // namespace

TriangleBlockMatrix::TriangleBlockMatrix(const Chart& chart, const std::vector<std::int64_t>& node,
                                         std::int64_t nodes)
    : chart_(chart), node_(node) {
  const std::size_t faces = chart.triangles.size();
  std::vector<std::uint64_t> keys;
  keys.reserve(3 * faces);
  for (const Triangle& t : chart.triangles)
    for (int e = 0; e < 3; ++e) {
      const std::int64_t a = node[t[e]], b = node[t[(e + 1) % 3]];
      if (a >= 0 && b >= 0 && a != b) keys.push_back(pair_key(std::min(a, b), std::max(a, b)));
    }
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());

  // Column 2p holds (2p, 2p), (2p+1, 2p), then rows 2q, 2q+1 of each neighbour q > p; column 2p+1 holds
  // (2p+1, 2p+1) then the same rows: both are sorted because the keys are sorted by (p, q).
  std::vector<std::int64_t> first(static_cast<std::size_t>(nodes) + 1, 0);  // first key of each node p
  for (std::uint64_t key : keys) ++first[(key >> 32) + 1];
  for (std::int64_t p = 0; p < nodes; ++p) first[p + 1] += first[p];
  const std::int64_t size = 2 * nodes;
  const std::int64_t nonzeros = 3 * nodes + 4 * static_cast<std::int64_t>(keys.size());
  lower_.resize(size, size);
  lower_.resizeNonZeros(nonzeros);
  int* outer = lower_.outerIndexPtr();
  int* inner = lower_.innerIndexPtr();
  diagonal_.resize(3 * static_cast<std::size_t>(nodes));
  std::int64_t at = 0;
  for (std::int64_t p = 0; p < nodes; ++p) {
    for (int column = 0; column < 2; ++column) {
      outer[2 * p + column] = static_cast<int>(at);
      if (column == 0) {
        diagonal_[3 * p] = at, inner[at++] = static_cast<int>(2 * p);
        diagonal_[3 * p + 1] = at, inner[at++] = static_cast<int>(2 * p + 1);
      } else {
        diagonal_[3 * p + 2] = at, inner[at++] = static_cast<int>(2 * p + 1);
      }
      for (std::int64_t i = first[p]; i < first[p + 1]; ++i) {
        const auto q = static_cast<std::int64_t>(keys[i] & 0xFFFFFFFFu);
        inner[at++] = static_cast<int>(2 * q);
        inner[at++] = static_cast<int>(2 * q + 1);
      }
    }
  }
  outer[size] = static_cast<int>(at);

  edge_.assign(12 * faces, -1);
  for (std::size_t f = 0; f < faces; ++f)
    for (int e = 0; e < 3; ++e) {
      const std::int64_t a = node[chart.triangles[f][e]], b = node[chart.triangles[f][(e + 1) % 3]];
      if (a < 0 || b < 0 || a == b) continue;
      const std::int64_t lo = std::min(a, b), hi = std::max(a, b);
      const auto i = std::lower_bound(keys.begin(), keys.end(), pair_key(lo, hi)) - keys.begin();
      const std::int64_t j = i - first[lo];  // rank of hi among lo's neighbours
      std::int64_t* slot = &edge_[4 * (3 * f + e)];
      slot[0] = outer[2 * lo] + 2 + 2 * j;      // (2hi,   2lo)
      slot[1] = outer[2 * lo + 1] + 1 + 2 * j;  // (2hi,   2lo+1)
      slot[2] = slot[0] + 1;                    // (2hi+1, 2lo)
      slot[3] = slot[1] + 1;                    // (2hi+1, 2lo+1)
    }
  set_zero();
}

void TriangleBlockMatrix::set_zero() { std::fill_n(lower_.valuePtr(), lower_.nonZeros(), 0.0); }

void TriangleBlockMatrix::add(std::size_t f, int k, int m, const Eigen::Matrix2d& block) {
  const Triangle& t = chart_.triangles[f];
  const std::int64_t a = node_[t[k]], b = node_[t[m]];
  if (a < 0 || b < 0) return;
  double* value = lower_.valuePtr();
  if (k == m) {
    value[diagonal_[3 * a]] += block(0, 0);
    value[diagonal_[3 * a + 1]] += block(1, 0);
    value[diagonal_[3 * a + 2]] += block(1, 1);
    return;
  }
  const int e = (m == (k + 1) % 3) ? k : m;  // the triangle edge joining corners k and m
  const std::int64_t* slot = &edge_[4 * (3 * f + e)];
  if (slot[0] < 0) return;
  const Eigen::Matrix2d b_hi_lo = a > b ? block : Eigen::Matrix2d(block.transpose());
  value[slot[0]] += b_hi_lo(0, 0);
  value[slot[1]] += b_hi_lo(0, 1);
  value[slot[2]] += b_hi_lo(1, 0);
  value[slot[3]] += b_hi_lo(1, 1);
}

}  // namespace unfold::param_detail
