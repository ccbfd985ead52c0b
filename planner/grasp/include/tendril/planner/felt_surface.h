#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "tendril/geometry/feasibility_result.h"

namespace tendril::planner {

/// The target vertices the arm has felt: those within a radius of a contact
/// point (touch as perception, beside the camera's sight).
///
/// A hash grid of cell = radius over the vertices answers each contact by
/// the 27 cells round it, so a knot's cost does not grow with the mesh.
class FeltSurface {
 public:
  /// Indexes `vertices_W` for contacts felt within `radius` metres (> 0).
  FeltSurface(const std::vector<Eigen::Vector3d>& vertices_W, double radius);

  /// Sets (*visible)[v] = 1 for every vertex v within the radius of a
  /// contact's point and remembers it as felt; returns how many of them
  /// were 0 before. visible must hold one flag per vertex.
  int Feel(const std::vector<Contact>& contacts,
           std::vector<std::uint8_t>* visible);

  /// Sets (*visible)[v] = 1 for every vertex felt so far (after an
  /// observer replaced the flags).
  void Apply(std::vector<std::uint8_t>* visible) const;

  /// How many vertices have been felt.
  int num_felt() const { return static_cast<int>(felt_ids_.size()); }

 private:
  std::int64_t CellKey(int ix, int iy, int iz) const;

  const std::vector<Eigen::Vector3d>* vertices_W_;
  double radius_;
  std::unordered_map<std::int64_t, std::vector<int>> cells_;
  std::vector<std::uint8_t> felt_;
  std::vector<int> felt_ids_;
};

}  // namespace tendril::planner
