#include "slam/kdtree.h"

#include <nanoflann.hpp>

namespace carbench::slam {

struct KdTree::Impl {
  struct Cloud {
    std::vector<double> pts;
    int dim = 2;
    std::size_t kdtree_get_point_count() const { return dim > 0 ? pts.size() / static_cast<std::size_t>(dim) : 0; }
    double kdtree_get_pt(std::size_t i, std::size_t d) const { return pts[i * static_cast<std::size_t>(dim) + d]; }
    template <class B>
    bool kdtree_get_bbox(B&) const { return false; }
  };
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud>, Cloud, -1, std::uint32_t>;
  Cloud cloud;
  std::unique_ptr<Tree> tree;
};

KdTree::KdTree(std::vector<double> points, int dim) : impl_(std::make_unique<Impl>()), dim_(dim) {
  impl_->cloud.pts = std::move(points);
  impl_->cloud.dim = dim;
  impl_->tree = std::make_unique<Impl::Tree>(dim, impl_->cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10));
}

KdTree::~KdTree() = default;

int KdTree::size() const { return static_cast<int>(impl_->cloud.kdtree_get_point_count()); }

int KdTree::knn(const double* query, int k, std::uint32_t* indices, double* sq_dists) const {
  if (size() == 0 || k <= 0) return 0;
  return static_cast<int>(impl_->tree->knnSearch(query, static_cast<std::size_t>(k), indices, sq_dists));
}

}  // namespace carbench::slam
