#include "pack/raster_pack.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <exception>
#include <iterator>
#include <limits>
#include <memory>
#include <numbers>
#include <numeric>
#include <optional>
#include <string>
#include <vector>

#include "pack/chart_mask.h"
#include "pack/chart_outline.h"
#include "pack/coverage.h"
#include "pack/min_area_box.h"

namespace unfold {
namespace {

constexpr int kAnyAngles = 16;           //!< evenly spaced turns considered with PackRotation::any
constexpr std::size_t kAllTurns = kAnyAngles + 2;  //!< with the minimum-area box angle and its quarter turn
constexpr std::size_t kSearchedTurns = 4;  //!< of those, the turns with the smallest boxes are searched,
constexpr std::size_t kAllTurnsCharts = 64;  //!< or all of them when there are at most this many charts
constexpr std::size_t kOwnMask = ~std::size_t{0};  //!< a turn that is no half turn of an earlier one
constexpr double kScaleTolerance = 0.005;  //!< bisection stops at this relative gap
constexpr std::size_t kChallengedCharts = 256;  //!< up to this many charts the order is searched further
constexpr double kChallengeStep = 0.01;  //!< both orders are tried this much above the best scale...
constexpr int kMaxChallenges = 3;        //!< ... this many times at most,
constexpr std::size_t kManyChallengesCharts = 128;  //!< or once above this many charts (each costs a layout)
constexpr double kGuessMargin = 0.998;     //!< the scale guessed from a layout's height, just below it
constexpr int kMaxShrinkSteps = 40;
constexpr double kShrink = 0.8;
constexpr double kFineShrink = 0.995;         //!< full-resolution retries after the half-resolution search
constexpr int kMinCoarseResolution = 256;     //!< below this the search runs at full resolution
constexpr double kPromotionStep = 0.01;       //!< the promoted search's steps of scale above the bisection's,
constexpr int kMaxPromotionSteps = 10;        //!< at most this many,
constexpr int kMaxPromotions = 8;             //!< each trying this many orders at most
//! Rows of a mask whose chords tell, before it is rasterized, where it cannot go; tested for masks at least
//! this many rows tall.
constexpr int kChordRows = 7;
constexpr double kMinChordMaskRows = 16;

//! A chart's mask at one turn and scale, and (once the chart is placed with it) the mask dilated by the gap.
struct TurnMask {
  RotatedMask mask;  //!< an empty bitmap when the turned chart does not fit the atlas
  std::optional<Bitmap> dilated;
};

//! The masks of the scale last laid out, by chart and turn. The promoted search and the challengers lay one
//! scale out in several chart orders, and a chart's mask depends only on its turn, the scale and the atlas.
struct MaskCache {
  double scale = 0.0;
  int resolution = 0, gap = 0;
  std::vector<std::vector<std::shared_ptr<TurnMask>>> masks;  //!< per chart and turn, null until rasterized
  //! Per chart, the turn that won when it was last placed, at any scale: searched first, its top bounds the
  //! other turns' searches sooner (the torus: 12% fewer atlas rows searched).
  std::vector<std::size_t> last_won;

  void use(double s, int r, int g, std::size_t charts) {
    if (last_won.size() != charts) last_won.assign(charts, 0);
    if (s == scale && r == resolution && g == gap && masks.size() == charts) return;
    scale = s, resolution = r, gap = g;
    masks.assign(charts, {});
  }
};

//! Placement of every chart at one scale (texels per chart unit).
struct Layout {
  std::vector<Spot> spots;
  std::vector<std::shared_ptr<TurnMask>> masks;  //!< the chosen mask of each chart
  int top = 0;                                   //!< the highest mask row used, plus one (atlas texels)
};

//! The area of the chart's bounding box with the chart turned by `turn`.
double turned_box_area(const PackChart& chart, double turn) {
  if (chart.points.empty()) return 0.0;
  const double c = std::cos(turn), s = std::sin(turn);
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(INFINITY), hi = Eigen::Vector2d::Constant(-INFINITY);
  for (const Eigen::Vector2d& p : chart.points) {
    const Eigen::Vector2d q(c * p.x() - s * p.y(), s * p.x() + c * p.y());
    lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
  }
  return (hi - lo).prod();
}

//! The height of the chart's bounding box with the chart turned by `turn`.
double turned_height(const PackChart& chart, double turn) {
  const double c = std::cos(turn), s = std::sin(turn);
  double lo = INFINITY, hi = -INFINITY;
  for (const Eigen::Vector2d& p : chart.points) {
    const double y = s * p.x() + c * p.y();
    lo = std::min(lo, y), hi = std::max(hi, y);
  }
  return chart.points.empty() ? 0.0 : hi - lo;
}

//! `box`: the chart's minimum-area box turn.
std::vector<double> rotations_of(const PackChart& chart, PackRotation mode, double box,
                                 std::size_t searched) {
  const double quarter = std::numbers::pi / 2;
  if (mode == PackRotation::none) return {0.0};
  if (mode == PackRotation::quarter) return {0.0, quarter};
  std::vector<double> out = {box, box + quarter};
  for (int k = 0; k < kAnyAngles; ++k) out.push_back(2 * std::numbers::pi * k / kAnyAngles);
  // Searching every turn costs a placement search each; keep the ones with the smallest bounding boxes
  // (stable: ties keep the order above, which starts with the minimum-area box).
  std::vector<std::pair<double, double>> boxes;  // (box area, turn)
  for (double turn : out) boxes.emplace_back(turned_box_area(chart, turn), turn);
  std::stable_sort(boxes.begin(), boxes.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  out.clear();
  for (std::size_t k = 0; k < std::min(searched, boxes.size()); ++k)
    // An axis-aligned chart's box turn is the first even turn, and its quarter the fifth: a turn tried twice
    // finds the same spot, which the first one wins.
    if (std::find(out.begin(), out.end(), boxes[k].second) == out.end()) out.push_back(boxes[k].second);
  return out;
}

//! Per turn: the earlier turn (itself no half turn) it is a half turn of, or kOwnMask. The even turns come in
//! such pairs, and a half turn's mask can be the other's reflected, at a fraction of a rasterization's cost
//! (the torus: pack 27 -> 22 ms).
std::vector<std::size_t> half_turns_of(const std::vector<double>& turns) {
  std::vector<std::size_t> out(turns.size(), kOwnMask);
  for (std::size_t r = 0; r < turns.size(); ++r)
    for (std::size_t q = 0; q < r && out[r] == kOwnMask; ++q) {
      const bool taken = std::find(out.begin(), out.end(), q) != out.end();
      if (out[q] == kOwnMask && !taken &&
          std::abs(std::remainder(turns[r] - turns[q] - std::numbers::pi, 2 * std::numbers::pi)) < 1e-9)
        out[r] = q;
    }
  return out;
}

double triangle_area(const PackChart& chart) {
  double area = 0.0;
  for (const auto& t : chart.triangles) {
    const Eigen::Vector2d u = chart.points[t[1]] - chart.points[t[0]], v = chart.points[t[2]] - chart.points[t[0]];
    area += 0.5 * std::abs(u.x() * v.y() - u.y() * v.x());
  }
  return area;
}

struct Problem {
  const std::vector<PackChart>* charts = nullptr;
  std::vector<std::vector<double>> rotations;  //!< per chart
  std::vector<ChartOutline> outlines;          //!< per chart: rasterized instead of its triangles when usable
  //! Per chart and turn: the earlier turn it is a half turn of, whose mask it reflects, or kOwnMask. Only
  //! the half-resolution search, which guides the final layout, pairs turns so; the full-resolution problem
  //! rasterizes every turn and leaves this empty.
  std::vector<std::vector<std::size_t>> half_turn_of;
  std::vector<std::vector<double>> heights;    //!< per chart and turn: the turned chart's height (chart units)
  std::vector<double> box_area, chart_area;    //!< per chart: its minimum-area box's area, its triangles'
  std::vector<std::size_t> order;              //!< by ChartOrder, ties by index
  double area = 0.0;                           //!< total triangle area in chart units
  int resolution = 0, gap = 0, border = 0, step = 1;
};

ChartMask chart_mask(const Problem& p, std::size_t c, double rotation, double scale, int max_side) {
  if (p.outlines[c].usable) return rasterize_outline(p.outlines[c], rotation, scale, max_side);
  return rasterize_chart((*p.charts)[c].points, (*p.charts)[c].triangles, rotation, scale, max_side);
}

//! The size chart_mask gives, without rasterizing.
std::array<int, 2> chart_mask_size(const Problem& p, std::size_t c, double rotation, double scale,
                                   int max_side) {
  const std::vector<Eigen::Vector2d>& points =
      p.outlines[c].usable ? p.outlines[c].points : (*p.charts)[c].points;
  return mask_size(points, rotation, scale, max_side);
}

//! The earlier turn whose mask chart c's turn r reflects, or kOwnMask (always, at full resolution).
std::size_t half_turn_of(const Problem& p, std::size_t c, std::size_t r) {
  return p.half_turn_of.empty() ? kOwnMask : p.half_turn_of[c][r];
}

//! The turn whose rasterization gives the mask of chart c at turn r, and so its size.
std::size_t rasterized_turn(const Problem& p, std::size_t c, std::size_t r) {
  const std::size_t other = half_turn_of(p, c, r);
  return other == kOwnMask ? r : other;
}

//! Chart c's mask at turn r and `scale`, made on first use: rasterized and described, or for a half turn in
//! the coarse search, the other turn's mask (made first) reflected. Only the task that tries turn r may call
//! it: that task tries its other turn too (turn_tasks).
std::shared_ptr<TurnMask> cached_mask(const Problem& p, std::size_t c, std::size_t r, double scale,
                                      std::vector<std::shared_ptr<TurnMask>>& cached) {
  if (cached[r]) return cached[r];
  auto made = std::make_shared<TurnMask>();
  if (const std::size_t other = half_turn_of(p, c, r); other != kOwnMask) {
    const RotatedMask& mask = cached_mask(p, c, other, scale, cached)->mask;
    if (mask.width > 0) made->mask = half_turned(mask, p.rotations[c][r]);
  } else {
    const int side = p.resolution - 2 * p.border;
    ChartMask raster = chart_mask(p, c, p.rotations[c][r], scale, side + 1);
    if (raster.bits.width() > 0) made->mask = describe_mask(p.rotations[c][r], std::move(raster));
  }
  cached[r] = made;
  return made;
}

//! The first atlas row where chart c's turn r may find a spot with its top at or below `max_top`, told before
//! its mask is made, or none when it surely finds none: its mask's chords, searched for as a mask
//! (chord_mask), need a spot first. Most turns lose to the first one searched (the one that won last time).
std::optional<int> first_row_that_may_hold(const Problem& p, const Coverage& coverage, std::size_t c,
                                           std::size_t r, double scale, int max_top) {
  // The chords cost the outline's edges and a search with a few runs: for a small mask about what its
  // rasterization and search cost (the perforated plate's 492 charts, every turn tested: pack 52 -> 68 ms).
  // An outline of many edges still pays for itself through the rows its search skips (spot's scan charts).
  if (!p.outlines[c].usable || p.heights[c][r] * scale < kMinChordMaskRows) return p.border;
  const int side = p.resolution - 2 * p.border;
  const std::size_t own = rasterized_turn(p, c, r);
  const MaskChords chords = mask_chords(p.outlines[c], p.rotations[c][own], scale, side + 1, kChordRows);
  if (chords.width == 0 || chords.chords.empty()) return p.border;  // cached_mask says what there is
  const auto spot =
      coverage.find(chord_mask(chords, own != r), p.border, p.resolution - 1 - p.border, p.step, max_top);
  if (!spot) return std::nullopt;
  return spot->y;
}

//! One turn of a chart: where its mask goes lowest, when it goes anywhere (top: the mask's top there).
struct Candidate {
  std::optional<Spot> spot;
  std::shared_ptr<TurnMask> mask;
  int top = 0;
};

//! best_turn for the first chart of a layout. On an empty atlas every turn whose mask fits goes to the
//! lowest, leftmost origin, so the lowest top is the shortest mask's: the sizes decide, and only the
//! winner is rasterized (on a small mesh, about a ninth of the masks a layout rasterized).
Result<std::optional<Candidate>> best_turn_on_empty_atlas(const Problem& p, std::size_t c, double scale,
                                                          std::vector<std::shared_ptr<TurnMask>>& cached) {
  const int lo = p.border, hi = p.resolution - 1 - p.border, side = hi - lo + 1;
  const int origin = align_up(lo, p.step);
  std::optional<std::size_t> shortest;
  int shortest_height = 0;
  for (std::size_t r = 0; r < p.rotations[c].size(); ++r) {
    const auto [width, height] =
        chart_mask_size(p, c, p.rotations[c][rasterized_turn(p, c, r)], scale, side + 1);
    if (width == 0 || origin + width - 1 > hi || origin + height - 1 > hi) continue;  // as Coverage::find
    if (!shortest || height < shortest_height) shortest = r, shortest_height = height;
  }
  if (!shortest) return std::optional<Candidate>{};
  try {
    std::shared_ptr<TurnMask> mask = cached_mask(p, c, *shortest, scale, cached);
    return std::optional<Candidate>{Candidate{Spot{static_cast<int>(*shortest), origin, origin},
                                              std::move(mask), origin + shortest_height}};
  } catch (const std::exception&) {
    return fail(Errc::internal, "pack: out of memory while placing a chart");
  }
}

//! The turns of chart c as best_turn's tasks: in the coarse search each turn with its half turn, whose mask
//! reflects its own; the second slot kOwnMask when there is none. The task with `first` comes first, `first`
//! first in it, then the others by their first turn.
std::vector<std::array<std::size_t, 2>> turn_tasks(const Problem& p, std::size_t c, std::size_t first) {
  const std::size_t turns = p.rotations[c].size();
  std::vector<std::size_t> half_turn(turns, kOwnMask);  // the other way round
  for (std::size_t r = 0; r < turns; ++r)
    if (const std::size_t other = half_turn_of(p, c, r); other != kOwnMask) half_turn[other] = r;
  if (first >= turns) first = 0;
  std::vector<std::array<std::size_t, 2>> tasks;
  tasks.reserve(turns);
  const std::size_t first_of = half_turn_of(p, c, first);
  const std::size_t first_other = first_of != kOwnMask ? first_of : half_turn[first];
  tasks.push_back({first, first_other});
  for (std::size_t r = 0; r < turns; ++r)
    if (r != first && r != first_other && half_turn_of(p, c, r) == kOwnMask)
      tasks.push_back({r, half_turn[r]});
  return tasks;
}

//! The best spot of chart c over its turns: the lowest top, then the leftmost, then the first turn. The turns
//! are tried at once on the run's executor (turn_tasks); each turn skips what cannot beat the lowest top found
//! so far (shared, so the skipping depends on timing, but it only ever drops turns that lose), and the winner
//! is picked after all in turn order: the same spot whatever the number of threads.
Result<std::optional<Candidate>> best_turn(const Problem& p, const Coverage& coverage, bool empty_atlas,
                                           std::size_t c, double scale, MaskCache& cache, RunContext& run) {
  const int lo = p.border, hi = p.resolution - 1 - p.border;
  const std::size_t turns = p.rotations[c].size();
  std::vector<std::shared_ptr<TurnMask>>& cached = cache.masks[c];
  cached.resize(turns);  // before the tasks: each fills only its own turns' slots
  if (empty_atlas) return best_turn_on_empty_atlas(p, c, scale, cached);
  std::vector<Candidate> candidates(turns);
  std::vector<char> failed(turns, 0);
  std::atomic<int> lowest_top{std::numeric_limits<int>::max()};
  auto try_turn = [&](std::size_t r) {
    // A turn whose mask is taller than the lowest top above the floor cannot beat it (a texel of slack for
    // the rounding of the mask's own height).
    if (lo + p.heights[c][r] * scale - 1.0 > lowest_top.load()) return;
    int first_row = lo;
    if (!cached[r]) {
      const std::optional<int> from = first_row_that_may_hold(p, coverage, c, r, scale, lowest_top.load());
      if (!from) return;
      first_row = *from;
    }
    const RotatedMask& m = cached_mask(p, c, r, scale, cached)->mask;
    if (m.width == 0) return;
    auto spot = coverage.find(m, lo, hi, p.step, lowest_top, first_row);
    if (!spot) return;
    const int top = spot->y + m.height;
    if (top > lowest_top.load()) return;
    for (int seen = lowest_top.load(); top < seen && !lowest_top.compare_exchange_weak(seen, top);) {
    }
    candidates[r] = Candidate{Spot{static_cast<int>(r), spot->x, spot->y}, cached[r], top};
  };
  const std::vector<std::array<std::size_t, 2>> tasks = turn_tasks(p, c, cache.last_won[c]);
  run.executor().parallel_for(tasks.size(), [&](std::size_t k) {
    for (std::size_t r : tasks[k]) {
      if (r == kOwnMask) continue;
      try {  // an executor's task must not throw: out of memory fails this job, not the helper thread
        try_turn(r);
      } catch (const std::exception&) {
        failed[r] = 1;
      }
    }
  });
  if (std::find(failed.begin(), failed.end(), 1) != failed.end())
    return fail(Errc::internal, "pack: out of memory while placing a chart");
  std::optional<Candidate> best;
  for (Candidate& candidate : candidates) {
    if (!candidate.spot) continue;
    if (best && (candidate.top > best->top || (candidate.top == best->top && candidate.spot->x >= best->spot->x)))
      continue;
    best = std::move(candidate);
  }
  if (best) cache.last_won[c] = static_cast<std::size_t>(best->spot->rotation);
  return best;
}

//! failed_at: where in p.order the chart was that found no place, when none is returned.
Result<std::optional<Layout>> try_scale(const Problem& p, double scale, MaskCache& cache, RunContext& run,
                                        std::size_t* failed_at = nullptr) {
  const std::vector<PackChart>& charts = *p.charts;
  cache.use(scale, p.resolution, p.gap, charts.size());
  Layout out;
  out.spots.resize(charts.size());
  out.masks.resize(charts.size());
  Coverage coverage(p.resolution, p.gap);
  for (std::size_t k = 0; k < p.order.size(); ++k) {
    if (k % 32 == 0) UNFOLD_RETURN_IF_ERROR(run.check());
    const std::size_t c = p.order[k];
    auto best = best_turn(p, coverage, k == 0, c, scale, cache, run);
    if (!best) return std::unexpected(best.error());
    if (!*best) {
      if (failed_at) *failed_at = k;
      return std::optional<Layout>{};
    }
    Candidate& chosen = **best;
    TurnMask& mask = *chosen.mask;
    if (!mask.dilated) mask.dilated = mask.mask.bitmap().dilated(p.gap);
    coverage.place(*mask.dilated, chosen.spot->x, chosen.spot->y);
    out.top = std::max(out.top, chosen.top);
    out.spots[c] = *chosen.spot;
    out.masks[c] = std::move(chosen.mask);
  }
  return std::optional<Layout>{std::move(out)};
}

//! The largest scale (texels per chart unit, within kScaleTolerance) at which every chart of `p` finds a place,
//! with its layout. `start`: the first scale tried (<= 0: from the charts' area).
Result<std::pair<double, Layout>> search_scale(const Problem& p, double start, MaskCache& cache,
                                               RunContext& run) {
  const double side = p.resolution - 2.0 * p.border;
  double hi = side / std::sqrt(p.area);  // every texel covered: no packing does better
  double lo = 0.0;
  std::optional<Layout> best;
  double scale = start > 0.0 && start < hi ? start : 0.9 * hi;
  for (int step = 0; step < kMaxShrinkSteps && !best; ++step, scale *= kShrink) {
    run.progress("pack", 0.05 * step);
    auto attempt = try_scale(p, scale, cache, run);
    if (!attempt) return std::unexpected(attempt.error());
    if (*attempt) lo = scale, best = std::move(*attempt);
    else hi = scale;
  }
  if (!best)
    return fail(Errc::unprocessable, "pack: " + std::to_string(p.order.size()) +
                                         " charts do not fit in the atlas (too many charts for the resolution "
                                         "and padding)");
  while (hi - lo > kScaleTolerance * hi) {
    run.progress("pack", 0.5 + 0.4 * (1.0 - (hi - lo) / hi));
    // A layout packs rows bottom up across the full width, so its height grows with the charts' area, the
    // square of the scale: the scale that would just reach the top is the guess, when it lies inside.
    const double used = best->top - p.border;
    const double guess = used > 0 ? kGuessMargin * lo * std::sqrt(side / used) : 0.0;
    const double slack = kScaleTolerance * hi;
    const double mid = guess > lo + slack && guess < hi - slack ? guess : 0.5 * (lo + hi);
    auto attempt = try_scale(p, mid, cache, run);
    if (!attempt) return std::unexpected(attempt.error());
    if (*attempt) lo = mid, best = std::move(*attempt);
    else hi = mid;
  }
  return std::pair<double, Layout>{lo, std::move(*best)};
}

//! Pushes the layout of `p` up in scale by steps of kPromotionStep while some order fits: at each step the
//! chart that found no place goes first and the charts are laid out again, up to kMaxPromotions times. The
//! greedy placement fails on a chart left without room; placed earlier it takes the room it needs and the
//! smaller charts fill in around it. p.order, scale and layout become the last order that fitted.
Status promote_failed_charts(Problem& p, double& scale, Layout& layout, MaskCache& cache, RunContext& run) {
  for (int step = 0; step < kMaxPromotionSteps; ++step) {
    const double trial = scale * (1.0 + kPromotionStep);
    const std::vector<std::size_t> fitted_order = p.order;
    bool fitted = false;
    // The orders that failed at this scale, up to the chart that found no place: the greedy layout of the
    // charts before it depends on nothing else, so an order that starts the same fails there too, and the
    // rotations often come back to one (the torus: 8 tries of 3 orders).
    std::vector<std::vector<std::size_t>> failed_prefixes;
    for (int k = 0; k < kMaxPromotions && !fitted; ++k) {
      std::size_t failed = 0;
      const auto known = std::find_if(
          failed_prefixes.begin(), failed_prefixes.end(),
          [&](const auto& prefix) { return std::equal(prefix.begin(), prefix.end(), p.order.begin()); });
      if (known != failed_prefixes.end()) {
        failed = known->size() - 1;
      } else {
        auto attempt = try_scale(p, trial, cache, run, &failed);
        if (!attempt) return std::unexpected(attempt.error());
        if (*attempt) {
          scale = trial, layout = std::move(**attempt), fitted = true;
          break;
        }
        failed_prefixes.emplace_back(p.order.begin(), p.order.begin() + failed + 1);
      }
      if (failed == 0) break;  // the first chart itself finds no place: no order helps
      std::rotate(p.order.begin(), p.order.begin() + failed, p.order.begin() + failed + 1);
    }
    if (!fitted) {
      p.order = fitted_order;
      break;
    }
  }
  return {};
}

PackResult finish(const Problem& p, double scale, const Layout& layout) {
  PackResult out;
  out.raster = true;
  out.scale = scale / p.resolution;
  out.placements.resize(layout.spots.size());
  for (std::size_t c = 0; c < layout.spots.size(); ++c) {
    const RotatedMask& m = layout.masks[c]->mask;
    const Eigen::Vector2d origin(layout.spots[c].x, layout.spots[c].y);
    out.placements[c] = Placement{m.rotation, (m.shift + origin) / p.resolution};
  }
  out.efficiency = out.scale * out.scale * p.area;
  return out;
}

//! Which charts go first.
enum class ChartOrder {
  box,   //!< largest minimum-area box first
  area,  //!< largest triangle area first
};

//! Puts p.order by `order`, ties by index.
void order_charts(Problem& p, ChartOrder order) {
  const std::vector<double>& keys = order == ChartOrder::area ? p.chart_area : p.box_area;
  p.order.resize(keys.size());
  std::iota(p.order.begin(), p.order.end(), std::size_t{0});
  std::stable_sort(p.order.begin(), p.order.end(),
                   [&](std::size_t a, std::size_t b) { return keys[a] > keys[b]; });
}

//! The charts' rotations, the gaps of `options`, and the charts in ChartOrder::box order.
Result<Problem> make_problem(const std::vector<PackChart>& charts, const PackOptions& options) {
  Problem p;
  p.charts = &charts;
  p.resolution = options.resolution;
  p.gap = raster_gap(options), p.border = raster_border(options), p.step = raster_alignment(options);
  if (p.resolution - 2 * p.border < 1)
    return fail(Errc::invalid_argument, "pack: mip_levels leave no room at this resolution", "/mip_levels");
  // Few charts are searched at every turn: irregular shapes find gaps at angles their boxes do not suggest
  // (corpus scans with 6-40 charts pack 1-11 points tighter), and the cost stays small.
  const std::size_t searched = charts.size() <= kAllTurnsCharts ? kAllTurns : kSearchedTurns;
  for (std::size_t c = 0; c < charts.size(); ++c) {
    const double box_turn = min_area_rotation(charts[c].points);
    p.chart_area.push_back(triangle_area(charts[c]));
    p.box_area.push_back(turned_box_area(charts[c], box_turn));
    p.area += p.chart_area.back();
    p.outlines.push_back(outline_of(charts[c].points, charts[c].triangles));
    p.rotations.push_back(rotations_of(charts[c], options.rotation, box_turn, searched));
    p.heights.emplace_back();
    for (double turn : p.rotations.back()) p.heights.back().push_back(turned_height(charts[c], turn));
  }
  // By default charts go by the area of their minimum-area box, not their own: a sprawling chart of little
  // area placed late finds no room wide enough left (7 of 8 corpus scans and assets pack tighter this way).
  order_charts(p, ChartOrder::box);
  if (!(p.area > 0.0)) return fail(Errc::unprocessable, "pack: the charts have no area to rasterize");
  return p;
}

//! One page of a fixed-density atlas: its coverage and the texels its charts' masks hold.
struct Page {
  Coverage coverage;
  std::int64_t used = 0;
};

std::int64_t set_texels(const RotatedMask& m) {
  std::int64_t n = 0;
  for (const MaskRun& r : m.runs) n += r.length();
  return n;
}

//! A chart's rotated masks at one scale, with the texels each holds.
struct ChartMasks {
  std::vector<RotatedMask> masks;
  std::vector<std::int64_t> texels;
};

//! Chart `c` rasterized at `scale` for each of its rotations (empty masks, too large for a page, dropped).
ChartMasks masks_of(const Problem& p, std::size_t c, double scale) {
  const int side = p.resolution - 2 * p.border;
  ChartMasks out;
  for (double rotation : p.rotations[c]) {
    ChartMask raster = chart_mask(p, c, rotation, scale, side + 1);
    if (raster.bits.width() == 0) continue;
    RotatedMask m = describe_mask(rotation, std::move(raster));
    out.texels.push_back(set_texels(m));
    out.masks.push_back(std::move(m));
  }
  return out;
}

//! The best spot on `page` over the masks (as try_scale: lowest top, then leftmost), and which mask.
std::optional<std::pair<Spot, std::size_t>> find_on_page(const Problem& p, const ChartMasks& chart,
                                                         const Page& page) {
  const std::vector<RotatedMask>& masks = chart.masks;
  const int lo = p.border, hi = p.resolution - 1 - p.border, side = hi - lo + 1;
  std::optional<std::pair<Spot, std::size_t>> best;
  for (std::size_t r = 0; r < masks.size(); ++r) {
    const RotatedMask& m = masks[r];
    if (chart.texels[r] > std::int64_t{side} * side - page.used) continue;  // too few free texels
    const int max_top = best ? best->first.y + masks[best->second].height : 1 << 30;
    auto spot = page.coverage.find(m, lo, hi, p.step, max_top);
    if (!spot) continue;
    const int top = spot->y + m.height;
    if (best && (top > max_top || (top == max_top && spot->x >= best->first.x))) continue;
    best = std::pair<Spot, std::size_t>{Spot{static_cast<int>(r), spot->x, spot->y}, r};
  }
  return best;
}

void place_on_page(const Problem& p, const ChartMasks& chart, std::size_t r, const Spot& spot, Page& page) {
  page.coverage.place(chart.masks[r].bitmap().dilated(p.gap), spot.x, spot.y);
  page.used += chart.texels[r];
}

//! Scale factors tried for a chart that does not fit an empty page, each kShrink of the previous.
constexpr int kMaxPageShrinkSteps = 60;

}  // namespace

int raster_gap(const PackOptions& options) { return (options.padding + 1) * (1 << options.mip_levels) - 1; }
int raster_border(const PackOptions& options) { return options.padding * (1 << options.mip_levels); }
int raster_alignment(const PackOptions& options) {
  return std::max(options.block_align ? 4 : 1, 1 << options.mip_levels);
}

namespace {

//! The full-resolution layout of `p` at the first of `scale`, kFineShrink x `scale`, ... where every chart
//! finds a place, with that scale.
Result<std::pair<double, Layout>> fit_shrinking(const Problem& p, double scale, MaskCache& cache,
                                                RunContext& run) {
  for (int step = 0; step < kMaxShrinkSteps; ++step, scale *= kFineShrink) {
    run.progress("pack", 0.9);
    auto attempt = try_scale(p, scale, cache, run);
    if (!attempt) return std::unexpected(attempt.error());
    if (*attempt) return std::pair<double, Layout>{scale, std::move(**attempt)};
  }
  return fail(Errc::unprocessable, "pack: the charts do not fit in the atlas at full resolution");
}

//! The scale search of raster_pack, in full-resolution scale (texels per chart unit at p.resolution).
struct ScaleSearch {
  bool coarse = false;             //!< run at half resolution; otherwise `layout` is the full-resolution one
  double scale = 0.0;              //!< after the promotions
  std::vector<std::size_t> order;  //!< after the promotions
  double searched_scale = 0.0;     //!< before them, in the chart order of `p`
  Layout layout;                   //!< at `scale`, in `order`, at the resolution searched
};

//! The scale search for the chart order of `p`. It runs on a half-resolution atlas (about 4x cheaper) and
//! promotes the charts that find no place there.
Result<ScaleSearch> search_scale_coarsely(const Problem& p, double start, MaskCache& cache, RunContext& run) {
  ScaleSearch out;
  out.coarse = p.resolution >= kMinCoarseResolution;
  Problem q = p;
  if (out.coarse) {
    q.resolution = p.resolution / 2, q.gap = (p.gap + 1) / 2, q.border = (p.border + 1) / 2;
    q.step = std::max(1, p.step / 2);
    for (const std::vector<double>& turns : q.rotations) q.half_turn_of.push_back(half_turns_of(turns));
  }
  const double factor = static_cast<double>(p.resolution) / q.resolution;
  auto searched = search_scale(q, start / factor, cache, run);
  if (!searched) return std::unexpected(searched.error());
  out.searched_scale = searched->first * factor;
  if (p.order.size() <= kChallengedCharts)
    UNFOLD_RETURN_IF_ERROR(promote_failed_charts(q, searched->first, searched->second, cache, run));
  out.scale = searched->first * factor;
  out.order = std::move(q.order);
  out.layout = std::move(searched->second);
  return out;
}

//! The full-resolution layout after a coarse search: it starts at the scale found there, in that order, and
//! shrinks until it fits.
Result<PackResult> fit_searched(Problem p, const ScaleSearch& searched, MaskCache& cache, RunContext& run) {
  const std::vector<std::size_t> order_searched = std::move(p.order);
  p.order = searched.order;
  auto fitted = fit_shrinking(p, searched.scale, cache, run);
  if (!fitted) return std::unexpected(fitted.error());
  // A promoted order can fit the half-resolution atlas yet need more shrinking at full resolution than the
  // searched one: then the searched order gets its own try, and the larger scale wins.
  if (fitted->first < searched.searched_scale && p.order != order_searched) {
    p.order = order_searched;
    auto other = fit_shrinking(p, searched.searched_scale, cache, run);
    if (!other) return std::unexpected(other.error());
    if (other->first > fitted->first) fitted = std::move(other);
  }
  return finish(p, fitted->first, fitted->second);
}

//! The layout of the first of `orders` in which every chart finds a place at `scale` texels per chart unit.
Result<std::optional<PackResult>> first_fitting(Problem& p, const std::vector<std::size_t> (&orders)[2],
                                                double scale, MaskCache& cache, RunContext& run) {
  for (const std::vector<std::size_t>& order : orders) {
    p.order = order;
    auto attempt = try_scale(p, scale, cache, run);
    if (!attempt) return std::unexpected(attempt.error());
    if (*attempt) return std::optional<PackResult>{finish(p, scale, **attempt)};
  }
  return std::optional<PackResult>{};
}

//! The scale a challenger tries above a layout of PackResult::scale `packed`.
double challenge_scale(double packed, int resolution) { return packed * resolution * (1.0 + kChallengeStep); }

}  // namespace

Result<PackResult> raster_pack(const std::vector<PackChart>& charts, const PackOptions& options, double start,
                               RunContext& run) {
  auto problem = make_problem(charts, options);
  if (!problem) return std::unexpected(problem.error());
  Problem& p = *problem;
  MaskCache cache;
  auto searched = search_scale_coarsely(p, start, cache, run);
  if (!searched) return std::unexpected(searched.error());
  const bool challenged = charts.size() <= kChallengedCharts;
  // Which order wins depends on the charts' shapes: both orders challenge the layout one step of scale above
  // it (the full search ran at half resolution), as long as one of them wins; above kManyChallengesCharts
  // only once (armadillo, 193 charts: 0.606 -> 0.618 for 0.06 s; three times gave 0.630 for 0.35 s, most of
  // the job). The orders share the problem's outlines and turns.
  std::vector<std::size_t> orders[2];
  orders[0] = p.order;  // ChartOrder::box
  order_charts(p, ChartOrder::area);
  orders[1] = p.order;
  const int challenges = !challenged ? 0 : charts.size() > kManyChallengesCharts ? 1 : kMaxChallenges;
  std::optional<PackResult> best;
  int step = 0;
  double failed_challenge = 0.0;
  if (searched->coarse && challenges > 0) {
    // The full-resolution layout at the searched scale nearly always fits, so the first challenge would be
    // tried at this scale: tried first, a win makes that layout needless (the torus: 22 layouts -> 21),
    // and a loss is remembered, not tried again.
    const double scale = challenge_scale(searched->scale / p.resolution, options.resolution);
    auto challenger = first_fitting(p, orders, scale, cache, run);
    if (!challenger) return std::unexpected(challenger.error());
    if (*challenger) {
      best = std::move(**challenger);
      step = 1;
    } else {
      failed_challenge = scale;
    }
  }
  if (!best) {
    p.order = orders[0];
    auto fitted = searched->coarse ? fit_searched(p, *searched, cache, run)
                                   : Result<PackResult>(finish(p, searched->scale, searched->layout));
    if (!fitted) return std::unexpected(fitted.error());
    best = std::move(*fitted);
  }
  for (; step < challenges; ++step) {
    const double scale = challenge_scale(best->scale, options.resolution);
    if (scale == failed_challenge) break;  // the same scale, so the same layouts: tried already
    auto challenger = first_fitting(p, orders, scale, cache, run);
    if (!challenger) return std::unexpected(challenger.error());
    if (!*challenger) break;
    best = std::move(**challenger);
  }
  return std::move(*best);
}

}  // namespace unfold

namespace unfold {

Result<PackResult> raster_pack_pages(const std::vector<PackChart>& charts, const PackOptions& options,
                                     RunContext& run) {
  auto problem = make_problem(charts, options);
  if (!problem) return std::unexpected(problem.error());
  const Problem& p = *problem;
  const double scale = options.texels_per_unit;
  std::vector<Page> pages;
  PackResult out;
  out.raster = true;
  out.scale = scale / p.resolution;
  out.placements.resize(charts.size());
  out.page.assign(charts.size(), 0);
  for (std::size_t k = 0; k < p.order.size(); ++k) {
    UNFOLD_RETURN_IF_ERROR(run.check());
    run.progress("pack", static_cast<double>(k) / p.order.size());
    const std::size_t c = p.order[k];
    ChartMasks masks = masks_of(p, c, scale);
    std::optional<std::pair<Spot, std::size_t>> found;
    std::size_t target = 0;
    for (; target < pages.size() && !found; ++target) found = find_on_page(p, masks, pages[target]);
    if (found) --target;
    double shrink = 1.0;
    if (!found) {  // a new page; a chart too large even for an empty page is scaled down until it fits
      pages.push_back(Page{Coverage(p.resolution, p.gap), 0});
      target = pages.size() - 1;
      for (int step = 0;; ++step) {
        if (step > 0) masks = masks_of(p, c, scale * shrink);
        found = find_on_page(p, masks, pages[target]);
        if (found || step + 1 >= kMaxPageShrinkSteps) break;
        shrink *= kShrink;
      }
      if (!found) return fail(Errc::unprocessable, "pack: a chart does not fit an empty page even scaled down");
      if (shrink < 1.0) ++out.scaled_down;
    }
    const RotatedMask& mask = masks.masks[found->second];
    place_on_page(p, masks, found->second, found->first, pages[target]);
    const Eigen::Vector2d origin(found->first.x, found->first.y);
    out.placements[c] = Placement{mask.rotation, (mask.shift + origin) / p.resolution, shrink};
    out.page[c] = static_cast<std::uint32_t>(target);
    out.efficiency += out.scale * out.scale * shrink * shrink * triangle_area(charts[c]);
  }
  out.pages = static_cast<std::uint32_t>(std::max<std::size_t>(1, pages.size()));
  out.efficiency /= out.pages;
  return out;
}

}  // namespace unfold
