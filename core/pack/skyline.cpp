#include "pack/skyline.h"

#include <algorithm>
#include <cmath>

namespace unfold {
namespace {

//! A horizontal piece of the skyline: [x, x + width) at height y.
struct Segment {
  double x, y, width;
};

//! Relative slack for floating-point comparisons against the bin's sides.
constexpr double kSlack = 1e-12;

struct Spot {
  std::size_t segment;
  double y;
};

//! The lowest (then leftmost) segment start where a box of width w fits, if any.
std::optional<Spot> find_spot(const std::vector<Segment>& sky, double w, double h, double width, double height) {
  std::optional<Spot> best;
  for (std::size_t i = 0; i < sky.size(); ++i) {
    const double x = sky[i].x;
    if (x + w > width * (1 + kSlack)) break;
    double y = 0.0;
    for (std::size_t j = i; j < sky.size() && sky[j].x < x + w; ++j) y = std::max(y, sky[j].y);
    if (y + h > height * (1 + kSlack)) continue;
    if (!best || y < best->y) best = Spot{i, y};
  }
  return best;
}

//! Raises the skyline under a box placed at segment `i`, height y + h, then merges equal neighbours.
void raise(std::vector<Segment>& sky, std::size_t i, double y, double w, double h) {
  const double x = sky[i].x, end = x + w;
  std::size_t j = i;
  while (j < sky.size() && sky[j].x + sky[j].width <= end) ++j;  // segments fully covered
  if (j < sky.size() && sky[j].x < end) {  // partly covered: keep its right part
    const double right = sky[j].x + sky[j].width;
    sky[j].x = end;
    sky[j].width = right - end;
  }
  sky.erase(sky.begin() + static_cast<std::ptrdiff_t>(i), sky.begin() + static_cast<std::ptrdiff_t>(j));
  sky.insert(sky.begin() + static_cast<std::ptrdiff_t>(i), Segment{x, y + h, w});
  if (i + 1 < sky.size() && sky[i + 1].y == sky[i].y) {
    sky[i].width = sky[i + 1].x + sky[i + 1].width - sky[i].x;
    sky.erase(sky.begin() + static_cast<std::ptrdiff_t>(i) + 1);
  }
  if (i > 0 && sky[i - 1].y == sky[i].y) {
    sky[i - 1].width = sky[i].x + sky[i].width - sky[i - 1].x;
    sky.erase(sky.begin() + static_cast<std::ptrdiff_t>(i));
  }
}

}  // namespace

Result<std::optional<std::vector<Eigen::Vector2d>>> skyline_pack(const std::vector<Eigen::Vector2d>& boxes,
                                                                 const std::vector<std::size_t>& order,
                                                                 double width, double height,
                                                                 const RunContext& run) {
  std::vector<Segment> sky{{0.0, 0.0, width}};
  std::vector<Eigen::Vector2d> corners(boxes.size(), Eigen::Vector2d::Zero());
  std::size_t placed = 0;
  for (std::size_t k : order) {
    if (++placed % 256 == 0) UNFOLD_RETURN_IF_ERROR(run.check());
    const double w = boxes[k].x(), h = boxes[k].y();
    const auto spot = find_spot(sky, w, h, width, height);
    if (!spot) return std::optional<std::vector<Eigen::Vector2d>>{};
    corners[k] = Eigen::Vector2d(sky[spot->segment].x, spot->y);
    raise(sky, spot->segment, spot->y, w, h);
  }
  return std::optional<std::vector<Eigen::Vector2d>>{std::move(corners)};
}

}  // namespace unfold
