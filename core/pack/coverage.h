#pragma once
//! The raster packer's atlas: a coverage bitmap of placed (dilated) chart masks. A search for a free spot
//! jumps over occupied stretches a 64-bit word at a time, and skips rows too full for the mask's widest runs.

#include <atomic>
#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include "pack/bitmap.h"
#include "pack/chart_mask.h"
#include "pack/chart_outline.h"

namespace unfold {

//! A run of set texels on one mask row: a solid stretch that must land on free atlas texels.
struct MaskRun {
  int row = 0;
  int a = 0, b = 0;  //!< first and last texel
  int length() const { return b - a + 1; }
};

//! A chart's mask at one rotation, described by its runs: the mask fits where every run lands on clear
//! texels. The runs are the mask: its bitmap is released once described (a job's masks at one scale were most
//! of a small job's heap: 3.4 of 6.8 MB on the torus), and bitmap() rebuilds it for the few that are placed.
struct RotatedMask {
  double rotation = 0.0;
  Eigen::Vector2d shift = Eigen::Vector2d::Zero();  //!< as ChartMask::shift
  int width = 0, height = 0;  //!< the mask's size in texels (0 x 0: the turned chart fits no atlas)
  std::vector<MaskRun> runs;  //!< every run of every row, longest first (ties by row, then column): long
                              //!< runs are the likeliest to collide, so a search tests them first
  //! The mask rows with the longest runs, as (row, its longest run), longest first (ties by row): a few
  //! of them tell most origins that cannot hold the mask.
  std::vector<std::pair<int, int>> widest_rows;

  //! The mask's texels, from its runs.
  Bitmap bitmap() const;
};

//! The mask's runs, widest rows and size (its bitmap released).
RotatedMask describe_mask(double rotation, ChartMask mask);

//! A mask of the same chart turned by a further half turn (`rotation`: m's plus pi): m's texels reflected
//! through its center, with the shift that puts the turned chart on them. It holds the chart as m does, but
//! a rasterization would shift the chart by a fraction of a texel, so some texels differ. Its runs and widest
//! rows are describe_mask's of the reflected bits, without rasterizing or scanning.
RotatedMask half_turned(const RotatedMask& m, double rotation);

//! A stand-in for a mask not rasterized yet: the mask's chords (mask_chords) as its only runs, in a frame of
//! the mask's size; `half_turn`: for the mask of the chords' turn reflected (half_turned). The mask holds
//! every chord texel, so each of its spots is one of the stand-in's: a search for the stand-in tells where
//! the mask cannot go (nowhere before the stand-in's spot), at the cost of a few runs instead of a
//! rasterization and all of the mask's runs.
RotatedMask chord_mask(const MaskChords& chords, bool half_turn);

//! The multiple of `step` (a power of two) at or above v: with v = lo, the first origin Coverage::find tries,
//! where any mask that fits goes on an empty atlas.
inline int align_up(int v, int step) { return (v + step - 1) & ~(step - 1); }

//! Where a mask's origin goes, in atlas texels.
struct Spot {
  int rotation = -1;  //!< index of the chosen turn (set by the caller)
  int x = 0, y = 0;
};

class Coverage {
 public:
  //! An empty atlas of resolution^2 texels, grown by `gap` on every side: placed charts are stored dilated
  //! by the gap, so a mask fits where it meets no set texel.
  Coverage(int resolution, int gap);

  //! The lowest, then leftmost origin for `m` in [lo, hi]^2 with y + height <= max_top, origins on
  //! multiples of `step`, on rows from `first_row` up (a row below it surely holds no spot).
  std::optional<Spot> find(const RotatedMask& m, int lo, int hi, int step, int max_top,
                           int first_row = 0) const;
  //! The same, with a bound that other searches may lower while this one runs: it is read at every row, so a
  //! search stops as soon as it cannot beat what another found.
  std::optional<Spot> find(const RotatedMask& m, int lo, int hi, int step, const std::atomic<int>& max_top,
                           int first_row = 0) const;

  //! ORs in a mask dilated by the gap (its origin gap texels below and left of the mask's own).
  void place(const Bitmap& dilated, int x, int y);

 private:
  int gap_;
  int width_;
  Bitmap bits_;
  std::vector<int> free_run_;  //!< the longest clear stretch per row

  //! False when some mask row's longest run is longer than every clear stretch of the atlas row it would land on.
  bool rows_can_hold(const RotatedMask& m, int y) const;
  //! The smallest origin >= x (on `step`) that run `hint` and then every other run might fit at, or x itself
  //! when every run lands on clear texels at x (the mask fits there). `hint` becomes the run that failed.
  int next_by_runs(const RotatedMask& m, int& hint, int x, int y, int step) const;
  template <class Bound>
  std::optional<Spot> find_below(const RotatedMask& m, int lo, int hi, int step, const Bound& max_top,
                                 int first_row) const;
};

}  // namespace unfold
