#include "slam/correlative_matcher.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace carbench::slam {

// The source points rotated by one candidate yaw and placed at the guess's translation, as
// grid cells: a translation by (dx, dy) cells is then an integer offset of every lookup.
struct CorrelativeGrid::Rotated {
  double yaw = 0.0;
  std::vector<int> cx, cy;
};

namespace {

struct Candidate {
  int angle = 0;
  int dx = 0, dy = 0;  // first translation offset of the block, cells
  double score = 0.0;
};

// Angular step that moves the farthest (90th percentile) point by about one cell (Hess et al.).
double angularStep(const Points2& source, double resolution_m) {
  std::vector<double> r;
  r.reserve(source.size());
  for (const auto& p : source) r.push_back(p.norm());
  if (r.empty()) return 0.01;
  const auto q = r.begin() + static_cast<std::ptrdiff_t>(0.9 * static_cast<double>(r.size() - 1));
  std::nth_element(r.begin(), q, r.end());
  const double range = std::max(*q, 4.0 * resolution_m);
  return std::acos(1.0 - resolution_m * resolution_m / (2.0 * range * range));
}

void sortByScore(std::vector<Candidate>& c) {
  std::stable_sort(c.begin(), c.end(), [](const Candidate& a, const Candidate& b) { return a.score > b.score; });
}

}  // namespace

CorrelativeGrid::CorrelativeGrid(const Points2& target, const CorrelativeParams& params, int levels) : params_(params) {
  buildLikelihood(target);
  buildPooled(std::max(0, levels));
}

void CorrelativeGrid::buildLikelihood(const Points2& target) {
  const double res = params_.resolution_m;
  const int radius = static_cast<int>(std::ceil(3.0 * params_.sigma_m / res));
  double x0 = std::numeric_limits<double>::max(), y0 = x0, x1 = -x0, y1 = -x0;
  for (const auto& p : target) {
    x0 = std::min(x0, p.x());
    y0 = std::min(y0, p.y());
    x1 = std::max(x1, p.x());
    y1 = std::max(y1, p.y());
  }
  if (target.empty()) x0 = y0 = x1 = y1 = 0.0;
  origin_x_ = x0 - (radius + 1) * res;
  origin_y_ = y0 - (radius + 1) * res;
  width_ = static_cast<int>(std::ceil((x1 - origin_x_) / res)) + radius + 2;
  height_ = static_cast<int>(std::ceil((y1 - origin_y_) / res)) + radius + 2;
  std::vector<float> g(static_cast<std::size_t>(width_) * height_, 0.0f);
  // The kernel is evaluated on a 1/8-cell table of squared distances (no exp per cell).
  const double inv2s2 = 1.0 / (2.0 * params_.sigma_m * params_.sigma_m);
  const double table_step = res / 8.0;
  const double reach = (radius + 1) * res * 1.5;
  std::vector<float> kernel(static_cast<std::size_t>(reach * reach / (table_step * table_step)) + 2);
  for (std::size_t i = 0; i < kernel.size(); ++i) kernel[i] = static_cast<float>(std::exp(-static_cast<double>(i) * table_step * table_step * inv2s2));
  for (const auto& p : target) {
    const int px = static_cast<int>(std::floor((p.x() - origin_x_) / res));
    const int py = static_cast<int>(std::floor((p.y() - origin_y_) / res));
    for (int iy = std::max(0, py - radius); iy <= std::min(height_ - 1, py + radius); ++iy) {
      const double ey = origin_y_ + (iy + 0.5) * res - p.y();
      for (int ix = std::max(0, px - radius); ix <= std::min(width_ - 1, px + radius); ++ix) {
        const double ex = origin_x_ + (ix + 0.5) * res - p.x();
        const auto k = std::min(kernel.size() - 1, static_cast<std::size_t>((ex * ex + ey * ey) / (table_step * table_step)));
        float& cell = g[static_cast<std::size_t>(iy) * width_ + ix];
        cell = std::max(cell, kernel[k]);
      }
    }
  }
  grids_.push_back(std::move(g));
}

void CorrelativeGrid::buildPooled(int levels) {
  // Level d from level d-1: the max of the four 2^(d-1) blocks, as a horizontal then a vertical
  // pass. Cells past the edge are 0 and all values are >= 0, so an edge cell keeps its own value.
  const std::size_t w = static_cast<std::size_t>(width_);
  for (int d = 1; d <= levels; ++d) {
    const std::size_t h = std::size_t{1} << (d - 1);
    const std::vector<float>& prev = grids_.back();
    std::vector<float> row_max(prev.size());
    for (std::size_t y = 0; y < static_cast<std::size_t>(height_); ++y) {
      const float* src = prev.data() + y * w;
      float* dst = row_max.data() + y * w;
      for (std::size_t x = 0; x < w; ++x) dst[x] = x + h < w ? std::max(src[x], src[x + h]) : src[x];
    }
    std::vector<float> g(prev.size());
    for (std::size_t y = 0; y < static_cast<std::size_t>(height_); ++y) {
      const float* a = row_max.data() + y * w;
      float* dst = g.data() + y * w;
      if (y + h < static_cast<std::size_t>(height_)) {
        const float* b = a + h * w;
        for (std::size_t x = 0; x < w; ++x) dst[x] = std::max(a[x], b[x]);
      } else {
        std::copy(a, a + w, dst);
      }
    }
    grids_.push_back(std::move(g));
  }
}

double CorrelativeGrid::blockScore(const Rotated& r, int level, int dx, int dy) const {
  const float* g = grids_[static_cast<std::size_t>(level)].data();
  const auto w = static_cast<unsigned>(width_), h = static_cast<unsigned>(height_);
  double sum = 0.0;
  for (std::size_t i = 0; i < r.cx.size(); ++i) {
    const auto x = static_cast<unsigned>(r.cx[i] + dx), y = static_cast<unsigned>(r.cy[i] + dy);
    if (x < w && y < h) sum += g[static_cast<std::size_t>(y) * w + x];
  }
  return r.cx.empty() ? 0.0 : sum / static_cast<double>(r.cx.size());
}

// The prior factor of a block: its largest value over the block's cells (the cell nearest the
// guess), so a block's bound stays an upper bound of every pose in it.
double CorrelativeGrid::prior(int level, int dx, int dy, int window, double turn_rad) const {
  if (params_.translation_cost_per_m <= 0.0 && params_.rotation_cost_per_rad <= 0.0) return 1.0;
  const int last = (1 << level) - 1;
  auto gap = [&](int lo) {  // cells from the guess to the nearest cell of [lo, lo + last] within the window
    const int hi = std::min(lo + last, window);
    return lo > 0 ? lo : (hi < 0 ? -hi : 0);
  };
  const double t = std::hypot(gap(dx), gap(dy)) * params_.resolution_m;
  const double c = params_.translation_cost_per_m * t + params_.rotation_cost_per_rad * std::abs(turn_rad);
  return std::exp(-c * c);
}

int CorrelativeGrid::levelsFor(double window_m, double resolution_m) {
  return static_cast<int>(std::ceil(std::log2(std::max(1.0, window_m / resolution_m))));
}

CorrelativeGrid::Rotated CorrelativeGrid::place(const Points2& source, const core::Pose2& pose) const {
  Rotated r;
  r.yaw = pose.yaw;
  r.cx.reserve(source.size());
  r.cy.reserve(source.size());
  for (const auto& p : transformPoints(source, pose)) {
    r.cx.push_back(static_cast<int>(std::floor((p.x() - origin_x_) / params_.resolution_m)));
    r.cy.push_back(static_cast<int>(std::floor((p.y() - origin_y_) / params_.resolution_m)));
  }
  return r;
}

double CorrelativeGrid::score(const Points2& source, const core::Pose2& pose) const {
  return blockScore(place(source, pose), 0, 0, 0);
}

CorrelativeResult CorrelativeGrid::match(const Points2& source, const core::Pose2& guess, const SearchWindow& window,
                                         double min_score) const {
  const double res = params_.resolution_m;
  const int w = static_cast<int>(std::ceil(window.linear_m / res));
  const double step = angularStep(source, res);
  const int na = static_cast<int>(std::ceil(window.angular_rad / step));
  // Step 1: the source at every candidate yaw, as grid cells at the guess's translation.
  std::vector<Rotated> rotated;
  rotated.reserve(static_cast<std::size_t>(2 * na + 1));
  for (int k = -na; k <= na; ++k) rotated.push_back(place(source, {guess.x, guess.y, guess.yaw + k * step}));
  // Step 2: the coarsest level's blocks over the whole window, best bound first.
  const int top = static_cast<int>(grids_.size()) - 1;
  const int block = 1 << top;
  std::vector<Candidate> cands;
  for (int a = 0; a < static_cast<int>(rotated.size()); ++a) {
    for (int dy = -w; dy <= w; dy += block) {
      for (int dx = -w; dx <= w; dx += block) {
        cands.push_back({a, dx, dy, blockScore(rotated[a], top, dx, dy) * prior(top, dx, dy, w, (a - na) * step)});
      }
    }
  }
  sortByScore(cands);
  // Step 3: depth-first branch and bound; a block whose bound cannot beat the best is pruned.
  CorrelativeResult best;
  best.scored = static_cast<long>(cands.size());
  best.pose = guess;
  best.score = min_score > 0.0 ? min_score : -1.0;
  struct Frame {
    std::vector<Candidate> cands;
    int level;
    std::size_t next = 0;
  };
  std::vector<Frame> stack;
  stack.push_back({std::move(cands), top});
  while (!stack.empty()) {
    Frame& f = stack.back();
    if (f.next >= f.cands.size() || f.cands[f.next].score <= best.score) {
      stack.pop_back();
      continue;
    }
    const Candidate c = f.cands[f.next++];
    const int level = f.level;
    if (level == 0) {
      best.found = true;
      best.score = c.score;
      best.pose = {guess.x + c.dx * res, guess.y + c.dy * res, core::wrapAngle(rotated[c.angle].yaw)};
      continue;
    }
    const int h = 1 << (level - 1);
    std::vector<Candidate> children;
    for (int oy = 0; oy < 2; ++oy) {
      for (int ox = 0; ox < 2; ++ox) {
        const int dx = c.dx + ox * h, dy = c.dy + oy * h;
        if (dx > w || dy > w) continue;
        children.push_back({c.angle, dx, dy, blockScore(rotated[c.angle], level - 1, dx, dy) * prior(level - 1, dx, dy, w, (c.angle - na) * step)});
        ++best.scored;
      }
    }
    sortByScore(children);
    stack.push_back({std::move(children), level - 1});
  }
  if (!best.found) best.score = 0.0;
  return best;
}

}  // namespace carbench::slam
