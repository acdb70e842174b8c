#include "slam/scan_context.h"

#include <algorithm>
#include <cmath>

#include "core/angles.h"
#include "slam/kdtree.h"

namespace carbench::slam {

ScanContext makeScanContext(const Points2& points, const ScanContextParams& params) {
  ScanContext sc;
  sc.desc = Eigen::MatrixXf::Zero(params.rings, params.sectors);
  const double two_pi = 2.0 * core::kPi;
  for (const auto& p : points) {
    const double r = p.norm();
    if (r >= params.max_radius_m || r <= 0.0) continue;
    double a = std::atan2(p.y(), p.x());
    if (a < 0.0) a += two_pi;
    const int ring = std::min(params.rings - 1, static_cast<int>(r / params.max_radius_m * params.rings));
    const int sector = std::min(params.sectors - 1, static_cast<int>(a / two_pi * params.sectors));
    sc.desc(ring, sector) = 1.0f;
  }
  sc.ring_key = sc.desc.rowwise().mean();
  sc.sector_key = sc.desc.colwise().mean().transpose();
  return sc;
}

namespace {

double shiftedDistance(const ScanContext& q, const ScanContext& c, int k) {
  const int S = static_cast<int>(q.desc.cols());
  double sum = 0.0;
  int cols = 0;
  for (int s = 0; s < S; ++s) {
    const auto cq = q.desc.col((s + k) % S);
    const auto cc = c.desc.col(s);
    const float nq = cq.norm(), nc = cc.norm();
    if (nq == 0.0f || nc == 0.0f) continue;  // empty sectors (e.g. behind a 180-degree laser) say nothing
    sum += cq.dot(cc) / (nq * nc);
    ++cols;
  }
  return cols == 0 ? 1.0 : 1.0 - sum / cols;
}

}  // namespace

double scanContextDistance(const ScanContext& query, const ScanContext& candidate, int window, int* shift) {
  const int S = static_cast<int>(query.desc.cols());
  int coarse = 0;
  if (window >= 0) {
    // Coarse shift from the sector keys (a 1-D circular alignment).
    double best = 1e300;
    for (int k = 0; k < S; ++k) {
      double d = 0.0;
      for (int s = 0; s < S; ++s) {
        const double e = query.sector_key((s + k) % S) - candidate.sector_key(s);
        d += e * e;
      }
      if (d < best) {
        best = d;
        coarse = k;
      }
    }
  }
  const int lo = window < 0 ? 0 : coarse - window;
  const int hi = window < 0 ? S - 1 : coarse + window;
  double best = 2.0;
  int best_k = 0;
  for (int k = lo; k <= hi; ++k) {
    const int kk = ((k % S) + S) % S;
    const double d = shiftedDistance(query, candidate, kk);
    if (d < best) {
      best = d;
      best_k = kk;
    }
  }
  if (shift) *shift = best_k;
  return best;
}

struct ScanContextDatabase::Index {
  Index(std::vector<double> keys, int dim) : tree(std::move(keys), dim) {}
  KdTree tree;
};

ScanContextDatabase::ScanContextDatabase(ScanContextParams params) : params_(params) {}
ScanContextDatabase::~ScanContextDatabase() = default;

void ScanContextDatabase::add(int id, double stamp, ScanContext sc) {
  entries_.push_back({id, stamp, std::move(sc)});
  if (static_cast<int>(entries_.size()) - indexed_ >= params_.rebuild_every) rebuild();
}

void ScanContextDatabase::rebuild() {
  std::vector<double> keys;
  keys.reserve(entries_.size() * static_cast<std::size_t>(params_.rings));
  for (const auto& e : entries_) {
    for (int r = 0; r < params_.rings; ++r) keys.push_back(e.sc.ring_key(r));
  }
  index_ = std::make_unique<Index>(std::move(keys), params_.rings);
  indexed_ = static_cast<int>(entries_.size());
}

std::vector<LoopCandidate> ScanContextDatabase::query(const ScanContext& sc, double stamp, int max_results) const {
  std::vector<int> pool;
  if (index_) {
    std::vector<double> q(sc.ring_key.data(), sc.ring_key.data() + sc.ring_key.size());
    // Ask for more than needed: the nearest ring keys are often the recent, too-young frames.
    const int k = std::min(indexed_, params_.candidates * 3);
    std::vector<std::uint32_t> idx(static_cast<std::size_t>(k));
    std::vector<double> d2(static_cast<std::size_t>(k));
    const int n = index_->tree.knn(q.data(), k, idx.data(), d2.data());
    int taken = 0;
    for (int i = 0; i < n && taken < params_.candidates; ++i) {
      if (stamp - entries_[idx[i]].stamp < params_.min_time_gap_s) continue;
      pool.push_back(static_cast<int>(idx[i]));
      ++taken;
    }
  }
  // Entries not yet in the tree: checked directly (few, and usually too young anyway).
  for (int i = indexed_; i < static_cast<int>(entries_.size()); ++i) {
    if (stamp - entries_[i].stamp >= params_.min_time_gap_s) pool.push_back(i);
  }
  std::vector<LoopCandidate> out;
  for (int i : pool) {
    LoopCandidate c;
    c.id = entries_[i].id;
    c.distance = scanContextDistance(sc, entries_[i].sc, params_.shift_window, &c.shift);
    c.yaw_rad = core::wrapAngle(-2.0 * core::kPi * c.shift / params_.sectors);
    if (c.distance <= params_.distance_threshold) out.push_back(c);
  }
  std::sort(out.begin(), out.end(), [](const LoopCandidate& a, const LoopCandidate& b) { return a.distance < b.distance; });
  if (static_cast<int>(out.size()) > max_results) out.resize(static_cast<std::size_t>(max_results));
  return out;
}

}  // namespace carbench::slam
