// A static KD-tree over points of any dimension (nanoflann underneath, kept out of the headers).
// Built once; queries are const and thread-safe.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

namespace carbench::slam {

class KdTree {
 public:
  // `points` holds size/dim points, row-major; the tree keeps its own copy.
  KdTree(std::vector<double> points, int dim);
  ~KdTree();
  KdTree(const KdTree&) = delete;
  KdTree& operator=(const KdTree&) = delete;

  int size() const;
  int dim() const { return dim_; }
  // The k nearest points: indices and squared distances, nearest first. Returns the count found.
  int knn(const double* query, int k, std::uint32_t* indices, double* sq_dists) const;
  // The nearest point (index, squared distance); false if the tree is empty.
  bool nearest(const double* query, std::uint32_t* index, double* sq_dist) const {
    return knn(query, 1, index, sq_dist) == 1;
  }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int dim_;
};

}  // namespace carbench::slam
