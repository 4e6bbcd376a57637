#include "metrics/page_raster.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <limits>
#include <memory>
#include <mutex>
#include <numeric>
#include <optional>
#include <span>
#include <vector>

#include "common/int_rounding.h"

namespace unfold::metrics_detail {
namespace {

constexpr int kBandRows = 64;  //!< rows per band of a page's raster, a task each

//! A triangle in texel coordinates of its page, counter-clockwise.
struct TexelTriangle {
  std::array<Eigen::Vector2d, 3> p;
  double twice_area = 0;
};

//! Edge k as E(q) = a qx + b qy + c, >= 0 on the inner side of the CCW triangle.
struct Edge {
  double a = 0, b = 0, c = 0;
  double at(double x, double y) const { return a * x + b * y + c; }
};

//! The triangle's edges, and where each crosses a row: a x + k = 0 at x = -k * inverse_a. An edge nearly
//! parallel to the rows has inverse_a 0 and bounds no row (its quotient would be inexact).
struct Edges {
  std::array<Edge, 3> e;
  std::array<double, 3> inverse_a;
};

Edges edges_of(const TexelTriangle& t) {
  Edges out;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector2d& p = t.p[k];
    const Eigen::Vector2d& q = t.p[(k + 1) % 3];
    Edge& e = out.e[k];
    e.a = -(q.y() - p.y());
    e.b = q.x() - p.x();
    e.c = -(e.a * p.x() + e.b * p.y());
    out.inverse_a[k] = std::abs(e.a) >= 1e-6 * std::abs(e.b) ? 1.0 / e.a : 0.0;
  }
  return out;
}

//! The triangle's texel-space corners on its page, or false when it has no (finite, non-zero) area.
bool to_texels(const UvLayoutView& layout, std::size_t t, int resolution, TexelTriangle& out) {
  const double offset = layout.udim && !layout.page.empty() ? static_cast<double>(layout.page[t]) : 0.0;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector2d& uv = layout.corner_uv[3 * t + k];
    out.p[k] = Eigen::Vector2d((uv.x() - offset) * resolution, uv.y() * resolution);
  }
  const Eigen::Vector2d u = out.p[1] - out.p[0], v = out.p[2] - out.p[0];
  out.twice_area = u.x() * v.y() - u.y() * v.x();
  if (!std::isfinite(out.twice_area) || out.twice_area == 0) return false;
  if (out.twice_area < 0) std::swap(out.p[1], out.p[2]), out.twice_area = -out.twice_area;
  return true;
}

struct Box {
  int x0, y0, x1, y1;  //!< inclusive texel range, clipped to the page
};

Box clip(double minx, double miny, double maxx, double maxy, int r) {
  return {std::max(0, static_cast<int>(std::ceil(minx))), std::max(0, static_cast<int>(std::ceil(miny))),
          std::min(r - 1, static_cast<int>(std::floor(maxx))), std::min(r - 1, static_cast<int>(std::floor(maxy)))};
}

//! How far row_span widens each crossing, in texels, against rounding: of the crossing, of the reciprocal
//! that stands in for a division, and of the exact test itself. Each is a few ulps of the edge's terms
//! (up to about 2 x 8192 |b|) over |a| >= 1e-6 |b| (edges_of): under 1e-5 texels on a page of 8192. A whole
//! texel, as before, tested about two texels more per row for nothing: a seventh of the raster's time.
constexpr double kCrossingSlack = 1e-3;

//! The texels of [x0, x1] on a row where every edge's a x + k >= 0 might hold: a thin triangle's row is a
//! short stretch of its bounding box.
inline std::pair<int, int> row_span(const Edges& edges, const std::array<double, 3>& k, int x0, int x1) {
  double lo = x0, hi = x1;
  for (int i = 0; i < 3; ++i) {
    if (edges.inverse_a[i] == 0.0) continue;
    const double x = -k[i] * edges.inverse_a[i];
    if (edges.e[i].a > 0)
      lo = std::max(lo, x - kCrossingSlack);
    else
      hi = std::min(hi, x + kCrossingSlack);
  }
  if (!(lo <= hi)) return {x0, x0 - 1};
  return {ceil_to_int(lo), floor_to_int(hi)};  // inside [x0, x1], so in int's range
}

//! The texels of a row where `holds` (the exact test) does, from row_span trimmed at both ends: each edge's
//! test is monotone in x even in floating point (a product and sums rounded monotonically), so the texels
//! that pass are one run, and only its ends need the test.
template <class Test>
std::pair<int, int> exact_run(const Edges& edges, const std::array<double, 3>& k, int x0, int x1,
                              const Test& holds) {
  auto [a, b] = row_span(edges, k, x0, x1);
  while (a <= b && !holds(a)) ++a;
  while (b >= a && !holds(b)) --b;
  return {a, b};
}

//! A band of a page's rows, inclusive: the raster runs band by band on the executor, each band's texels
//! written by one task only.
struct Rows {
  int lo = 0, hi = -1;
};

//! What one band's raster found: its newly covered centers, and which charts touched it.
struct BandTally {
  std::uint64_t covered = 0;
  bool conflict = false;  //!< two charts touched one texel
  int labels = 0;         //!< distinct charts that touched the band, counted up to 2
  std::uint32_t first_label = kNone;

  void saw(std::uint32_t chart) {
    if (labels == 0)
      first_label = chart, labels = 1;
    else if (labels == 1 && chart != first_label)
      labels = 2;
  }
  void merge(const BandTally& o) {
    covered += o.covered;
    conflict |= o.conflict;
    if (o.labels > 0) saw(o.first_label);
    if (o.labels > 1) labels = 2;
  }
};

//! Rows a band's closest-pair search reads above its own: a pair is searched below kCap2 squared texels.
constexpr int kRowsAbove = static_cast<int>(kGutterCap);
static_assert(kGutterCap == kRowsAbove, "the search's reach is a whole number of rows");

//! The rows of a page that one band's raster and search need: the band's own rows, the row below them and
//! kRowsAbove rows above (clipped to the page). Each band rasterizes its window on its own thread, in a
//! buffer the thread reuses: a page-sized grid was 5 MiB at resolution 1024, most of a small job's fresh
//! memory, and a window fits in a core's cache. A window's rows are rasterized by every band that reads them,
//! so a texel's owner is the same in each.
class BandWindow {
 public:
  explicit BandWindow(int resolution) : r_(resolution) {}

  //! Clears the window of the band with rows `own`: only the stretches the last band claimed, since a
  //! small job's charts leave most of a page empty.
  void reset(Rows own) {
    own_ = own;
    lo_ = std::max(0, own.lo - 1), hi_ = std::min(r_ - 1, own.hi + kRowsAbove);
    const std::size_t rows = static_cast<std::size_t>(hi_ - lo_ + 1), own_rows = own.hi - own.lo + 1;
    if (owner_.size() < rows * r_) {
      owner_.assign(rows * r_, kNone);
      claimed_.assign(rows, Claimed{});
    }
    for (std::size_t row = 0; row < claimed_.size(); ++row)
      if (const Claimed& c = claimed_[row]; c.lo <= c.hi)
        std::fill(owner_.begin() + row * r_ + c.lo, owner_.begin() + row * r_ + c.hi + 1, kNone);
    std::fill(claimed_.begin(), claimed_.end(), Claimed{});
    covered_.assign(own_rows * r_, 0);
  }

  //! Centers inside the closed triangle on the band's own rows (uvjudge uses a top-left rule; a grid counts a
  //! shared center once).
  void cover_centers(const TexelTriangle& t, const Edges& edges, BandTally& tally) {
    const std::array<Edge, 3>& e = edges.e;
    const auto [lo, hi] = bounds(t);
    const Box b = clip(lo.x() - 0.5, lo.y() - 0.5, hi.x() - 0.5, hi.y() - 0.5, r_);
    for (int y = std::max(b.y0, own_.lo); y <= std::min(b.y1, own_.hi); ++y) {
      const double qy = y + 0.5;
      std::array<double, 3> k;  // edge value at texel x: a x + k
      for (int i = 0; i < 3; ++i) k[i] = 0.5 * e[i].a + e[i].b * qy + e[i].c;
      const auto [x0, x1] = exact_run(edges, k, b.x0, b.x1, [&](int x) {
        const double qx = x + 0.5;
        return e[0].at(qx, qy) >= 0 && e[1].at(qx, qy) >= 0 && e[2].at(qx, qy) >= 0;
      });
      std::uint8_t* row = covered_.data() + static_cast<std::size_t>(y - own_.lo) * r_;
      int fresh = 0;
      for (int x = x0; x <= x1; ++x) fresh += row[x] == 0;
      tally.covered += fresh;
      if (x0 <= x1) std::fill(row + x0, row + x1 + 1, std::uint8_t{1});
    }
  }

  //! Texels of the window whose closed square the closed triangle touches (separating axes: the box, then
  //! the 3 edges).
  void touch(const TexelTriangle& t, const Edges& edges, std::uint32_t chart, BandTally& tally) {
    const std::array<Edge, 3>& e = edges.e;
    const auto [lo, hi] = bounds(t);
    const Box b = clip(lo.x() - 1.0, lo.y() - 1.0, hi.x(), hi.y(), r_);
    const double slack = -1e-9 * (t.twice_area + 1);
    for (int y = std::max(b.y0, lo_); y <= std::min(b.y1, hi_); ++y) {
      std::array<double, 3> k;  // at the square's corner furthest along the edge's inner normal: a x + k
      for (int i = 0; i < 3; ++i)
        k[i] = (e[i].a > 0 ? e[i].a : 0.0) + e[i].b * (y + (e[i].b > 0 ? 1.0 : 0.0)) + e[i].c - slack;
      const auto [x0, x1] = exact_run(edges, k, b.x0, b.x1, [&](int x) {
        for (const Edge& edge : e)
          if (edge.at(x + (edge.a > 0 ? 1.0 : 0.0), y + (edge.b > 0 ? 1.0 : 0.0)) < slack) return false;
        return true;
      });
      if (x0 <= x1) claim_run(y, x0, x1, chart, tally);
    }
  }

  //! Lowers `best` (squared texels) to the squared distance of the closest texel centers of two charts with
  //! the lower one on the band's own rows, when they are closer. Threads searching other bands share
  //! `best`, so that a close pair one of them finds narrows every search; the result is the same: the
  //! closest pair is found from its row with any `best` above its distance.
  void closest_pair(std::atomic<int>& best) {
    boundary_.resize(static_cast<std::size_t>(r_));
    for (int y = own_.lo; y <= own_.hi; ++y) {
      const Claimed& c = claimed_[y - lo_];
      if (c.lo > c.hi) continue;  // no texel of the row is a chart's
      const int known = best.load(std::memory_order_relaxed);
      int found = known;
      mark_boundary(y, c, boundary_.data());
      for (int x = c.lo; x <= c.hi; ++x)
        if (boundary_[x]) found = std::min(found, search_from(x, y, owner_[index(x, y)], found));
      for (int seen = known; found < seen && !best.compare_exchange_weak(seen, found);) {
      }
    }
  }

 private:
  int r_;
  Rows own_;
  int lo_ = 0, hi_ = -1;               //!< the window's rows on the page
  std::vector<std::uint8_t> covered_;  //!< the own rows
  std::vector<std::uint32_t> owner_;   //!< the window's rows
  //! The columns of a window row that a chart claimed, first to last (none: lo > hi).
  struct Claimed {
    int lo = std::numeric_limits<int>::max(), hi = -1;
  };
  std::vector<Claimed> claimed_;  //!< per window row
  std::vector<std::uint8_t> boundary_;

  //! Where texel (x, y) of the page, a row of the window, is in owner_.
  std::size_t index(int x, int y) const { return static_cast<std::size_t>(y - lo_) * r_ + x; }

  static std::pair<Eigen::Vector2d, Eigen::Vector2d> bounds(const TexelTriangle& t) {
    return {t.p[0].cwiseMin(t.p[1]).cwiseMin(t.p[2]), t.p[0].cwiseMax(t.p[1]).cwiseMax(t.p[2])};
  }

  //! Texels [x0, x1] of row y touched by `chart`. A texel another chart touched is a conflict, after which
  //! closest_pair reads no owner, so the last claim may overwrite it.
  void claim_run(int y, int x0, int x1, std::uint32_t chart, BandTally& tally) {
    std::uint32_t* row = owner_.data() + index(0, y);
    int foreign = 0;  // branch-free, so that the loop vectorizes
    for (int x = x0; x <= x1; ++x) {
      foreign |= (row[x] != kNone) & (row[x] != chart);
      row[x] = chart;
    }
    tally.conflict |= foreign != 0;
    tally.saw(chart);
    Claimed& claimed = claimed_[y - lo_];
    claimed.lo = std::min(claimed.lo, x0), claimed.hi = std::max(claimed.hi, x1);
  }

  //! Marks the texels of row y that some chart owns and that have a 4-neighbour outside it (a neighbour off
  //! the page does not count): the closest pair of two charts is made of such texels. Only the row's
  //! claimed columns `c` can be owned, so only they are marked. Branch-free and unaliased, so that it
  //! vectorizes: most texels are inside a chart or empty.
  void mark_boundary(int y, Claimed c, std::uint8_t* __restrict boundary) const {
    const std::uint32_t* __restrict row = owner_.data() + index(0, y);
    const std::uint32_t* __restrict below = y > 0 ? row - r_ : row;  // off the page: the row itself
    const std::uint32_t* __restrict above = y + 1 < r_ ? row + r_ : row;
    auto at = [&](int x, std::uint32_t left, std::uint32_t right) {
      const std::uint32_t o = row[x];
      return static_cast<std::uint8_t>((o != kNone) &
                                       ((left != o) | (right != o) | (below[x] != o) | (above[x] != o)));
    };
    if (c.lo == 0) boundary[0] = at(0, row[0], r_ > 1 ? row[1] : row[0]), ++c.lo;
    if (c.hi == r_ - 1 && c.lo <= c.hi) boundary[r_ - 1] = at(r_ - 1, row[r_ - 2], row[r_ - 1]), --c.hi;
    for (int x = c.lo; x <= c.hi; ++x) boundary[x] = at(x, row[x - 1], row[x + 1]);
  }

  //! The closest texel of another chart within sqrt(best) (half window: each pair is seen from one side).
  int search_from(int x, int y, std::uint32_t c, int best) const {
    const int reach = ceil_to_int(std::sqrt(static_cast<double>(best)));
    for (int dy = 0; dy <= reach && dy * dy < best; ++dy) {
      const int ny = y + dy;
      if (ny > hi_) break;  // the page's last row, or beyond the cap
      for (int dx = dy == 0 ? 1 : -reach; dx <= reach; ++dx) {
        const int d2 = dx * dx + dy * dy, nx = x + dx;
        if (d2 >= best || nx < 0 || nx >= r_) continue;
        const std::uint32_t o = owner_[index(nx, ny)];
        if (o != kNone && o != c) best = d2;
      }
    }
    return best;
  }
};

//! One page's triangles sorted into bands of kBandRows rows, each band rasterized and searched by one task,
//! in any order and on any thread: a texel's owner is the last chart to claim it in input order (each band
//! keeps that order), and every figure is a sum, an OR or a minimum, so the merged tally and the closest
//! pair are those of one pass over the triangles.
class PageBands {
 public:
  PageBands(const UvLayoutView& layout, std::span<const std::uint32_t> chart,
            std::span<const std::uint32_t> triangles, int resolution)
      : layout_(layout), chart_(chart), resolution_(resolution) {
    const int r = resolution;
    for (int y = 0; y < r; y += kBandRows) rows_.push_back({y, std::min(r, y + kBandRows) - 1});
    triangles_.resize(rows_.size());
    for (std::uint32_t t : triangles) {
      TexelTriangle tri;
      if (chart[t] == kNone || !to_texels(layout, t, r, tri)) continue;
      // The rows cover_centers and touch can reach (touch's box starts a texel lower), clipped like theirs,
      // and the bands whose windows hold them: from the row below a band to kRowsAbove above it.
      const double lo = std::min({tri.p[0].y(), tri.p[1].y(), tri.p[2].y()}) - 1.0;
      const double hi = std::max({tri.p[0].y(), tri.p[1].y(), tri.p[2].y()});
      const int y0 = std::max(0, static_cast<int>(std::ceil(lo)));
      const int y1 = std::min(r - 1, static_cast<int>(std::floor(hi)));
      if (y0 > y1) continue;
      const int first = std::max(0, y0 - kRowsAbove) / kBandRows;
      const int last = std::min(r - 1, y1 + 1) / kBandRows;
      for (int b = first; b <= last; ++b) triangles_[b].push_back(t);
    }
    tallies_.resize(rows_.size());
    status_.resize(rows_.size());
  }

  std::size_t size() const { return rows_.size(); }

  //! Claims bands not yet taken and rasterizes and searches each, until none is left.
  void help(const RunContext& run) {
    std::optional<BandWindow> window;  // made once a band is claimed: a late helper may find none left
    for (std::size_t b; (b = next_.fetch_add(1)) < rows_.size();) {
      if (!window) window.emplace(resolution_);
      band(b, *window, run);
    }
  }

  //! Once every help() has returned: the page's tally, and its closest pair of charts (squared texels, below
  //! `best`).
  Result<std::pair<BandTally, int>> finish(int best, const RunContext& run) const {
    BandTally out;
    for (std::size_t b = 0; b < rows_.size(); ++b) {
      UNFOLD_RETURN_IF_ERROR(status_[b]);
      out.merge(tallies_[b]);
    }
    UNFOLD_RETURN_IF_ERROR(run.check());
    if (out.labels < 2) return std::pair{out, best};
    if (out.conflict) return std::pair{out, 0};
    return std::pair{out, std::min(best, closest_.load())};
  }

 private:
  //! Squared distances are searched below this: the page's search from kCap2 and the minimum with an earlier
  //! page's `best` (never above kCap2) give what a search from `best` gives.
  static constexpr int kCap2 = kRowsAbove * kRowsAbove + 1;

  UvLayoutView layout_;
  std::span<const std::uint32_t> chart_;
  int resolution_;
  std::vector<Rows> rows_;
  std::vector<std::vector<std::uint32_t>> triangles_;  //!< per band, those its window holds, in input order
  std::vector<BandTally> tallies_;
  std::vector<Status> status_;
  std::atomic<int> closest_{kCap2};  //!< the closest pair of the bands searched so far (squared texels)
  std::atomic<std::size_t> next_{0};

  //! Rasterizes band b's window and searches its closest pairs (once; b < size()). The tally counts the
  //! band's own centers, and the charts and conflicts of its whole window: both are the page's too. A pair
  //! needs two charts in the window, and a conflict makes the gutter 0 without one.
  void band(std::size_t b, BandWindow& window, const RunContext& run) {
    BandTally tally;  // local: the tallies of neighbouring bands share a cache line
    window.reset(rows_[b]);
    const std::vector<std::uint32_t>& triangles = triangles_[b];
    for (std::size_t i = 0; i < triangles.size(); ++i) {
      if (i % 4096 == 0 && !(status_[b] = run.check())) return;
      TexelTriangle tri;
      to_texels(layout_, triangles[i], resolution_, tri);
      const Edges edges = edges_of(tri);
      window.cover_centers(tri, edges, tally);
      window.touch(tri, edges, chart_[triangles[i]], tally);
    }
    tallies_[b] = tally;
    if (tally.labels >= 2 && !tally.conflict) window.closest_pair(closest_);
  }
};

}  // namespace

struct PageRaster::State {
  State(const UvLayoutView& l, int r) : layout(l), resolution(r) {}
  UvLayoutView layout;
  int resolution;
  std::span<const std::uint32_t> chart;
  std::vector<std::uint32_t> order;     //!< triangles by page, in input order within a page
  std::vector<std::size_t> page_start;  //!< where each page's triangles start in `order`, and the end
  std::unique_ptr<PageBands> first;  //!< the first page's bands, once start() made them
  std::atomic<bool> started{false};
  std::mutex mutex;
  std::condition_variable begun;  //!< start() or abandon() happened
  bool abandoned = false;
};

PageRaster::PageRaster(const UvLayoutView& layout, int resolution)
    : state_(std::make_unique<State>(layout, resolution)) {}

PageRaster::~PageRaster() = default;

void PageRaster::start(std::span<const std::uint32_t> chart) {
  State& s = *state_;
  const UvLayoutView& layout = s.layout;
  const std::size_t n = layout.triangles.size();
  s.chart = chart;
  s.order.resize(n);
  std::iota(s.order.begin(), s.order.end(), 0u);
  if (!layout.page.empty())
    std::stable_sort(s.order.begin(), s.order.end(),
                     [&](auto a, auto b) { return layout.page[a] < layout.page[b]; });
  for (std::size_t k = 0; k < n; ++k)
    if (k == 0 || (!layout.page.empty() && layout.page[s.order[k]] != layout.page[s.order[k - 1]]))
      s.page_start.push_back(k);
  s.page_start.push_back(n);
  if (s.page_start.size() > 1) {
    const std::span<const std::uint32_t> page(s.order.data(), s.page_start[1]);
    s.first = std::make_unique<PageBands>(layout, chart, page, s.resolution);
  }
  {
    std::lock_guard lock(s.mutex);
    s.started.store(true, std::memory_order_release);
  }
  s.begun.notify_all();
}

void PageRaster::abandon() {
  {
    std::lock_guard lock(state_->mutex);
    state_->abandoned = true;
  }
  state_->begun.notify_all();
}

void PageRaster::help(const RunContext& run, bool wait) {
  State& s = *state_;
  if (wait && !s.started.load(std::memory_order_acquire)) {
    // In slices, so that a cancelled or timed-out run stops waiting.
    constexpr std::chrono::milliseconds kSlice{20};
    std::unique_lock lock(s.mutex);
    while (!s.begun.wait_for(lock, kSlice, [&] { return s.started.load() || s.abandoned; }))
      if (!run.check()) return;
  }
  if (s.started.load(std::memory_order_acquire) && s.first) s.first->help(run);
}

Result<RasterFigures> PageRaster::finish(const RunContext& run) {
  State& s = *state_;
  if (!s.started.load(std::memory_order_acquire))
    return fail(Errc::internal, "metrics: the raster finished before it started");
  RasterFigures out;
  const std::size_t n = s.layout.triangles.size();
  std::uint32_t last = 0;
  for (std::size_t t = 0; t < n && !s.layout.page.empty(); ++t)
    if (s.chart[t] != kNone) last = std::max(last, s.layout.page[t]);
  out.pages = last + 1;
  const int cap2 = static_cast<int>(kGutterCap * kGutterCap) + 1;
  int best = cap2;
  bool any_pair = false;
  for (std::size_t p = 0; p + 1 < s.page_start.size(); ++p) {
    std::unique_ptr<PageBands> bands = std::move(s.first);
    if (p > 0) {
      const std::span<const std::uint32_t> page(s.order.data() + s.page_start[p],
                                                s.page_start[p + 1] - s.page_start[p]);
      bands = std::make_unique<PageBands>(s.layout, s.chart, page, s.resolution);
    }
    run.executor().parallel_for(bands->size(), [&](std::size_t) { bands->help(run); });  // whatever is left
    auto page = bands->finish(best, run);
    if (!page) return std::unexpected(page.error());
    out.covered += page->first.covered;
    if (page->first.labels < 2) continue;
    any_pair = true;
    best = std::min(best, page->second);
  }
  if (any_pair) {
    out.capped = best >= cap2;
    out.gutter = out.capped ? kGutterCap : std::sqrt(static_cast<double>(best));
  }
  return out;
}

}  // namespace unfold::metrics_detail
