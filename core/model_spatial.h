// Copyright 2026 celestim authors
// SPDX-License-Identifier: MIT
#pragma once

// A spatial index of spheres of very different sizes (craters, boulders, faces): one hash grid
// per octave of radius, each with cells twice its largest radius, so that a query visits a few
// cells per level whatever the size distribution. Deterministic: candidates come back in
// insertion order within a cell, cells in coordinate order.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <unordered_map>
#include <vector>

namespace celestim {

class SphereIndex {
 public:
  // Adds sphere `id` (any integer the caller chooses).
  void Insert(int id, const Eigen::Vector3d& centre, double radius) {
    int exponent = 0;
    // Radii below a millimetre share one level (cells would be needlessly fine).
    std::frexp(std::max(radius, 1e-3), &exponent);  // radius < 2^exponent
    Level& level = levels_[exponent];
    level.cell = std::ldexp(2.0, exponent);
    level.cells[Key(CellOf(centre, level.cell))].push_back(Item{id, centre, radius});
  }

  // Calls visit(id, centre, radius) for every sphere that may lie within `reach` of `point`
  // (every sphere with |centre − point| ≤ radius + reach is visited; a few more may be).
  template <class Visit>
  void ForEachNear(const Eigen::Vector3d& point, double reach, Visit&& visit) const {
    for (const auto& [exponent, level] : levels_) {
      const double extent = reach + 0.5 * level.cell;
      const Eigen::Vector3i lo = CellOf(point - Eigen::Vector3d::Constant(extent), level.cell);
      const Eigen::Vector3i hi = CellOf(point + Eigen::Vector3d::Constant(extent), level.cell);
      for (int x = lo.x(); x <= hi.x(); ++x) {
        for (int y = lo.y(); y <= hi.y(); ++y) {
          for (int z = lo.z(); z <= hi.z(); ++z) {
            const auto found = level.cells.find(Key({x, y, z}));
            if (found == level.cells.end()) continue;
            for (const Item& item : found->second) visit(item.id, item.centre, item.radius);
          }
        }
      }
    }
  }

  bool Empty() const { return levels_.empty(); }

 private:
  struct Item {
    int id;
    Eigen::Vector3d centre;
    double radius;
  };
  struct Level {
    double cell = 1;
    std::unordered_map<std::uint64_t, std::vector<Item>> cells;
  };

  static Eigen::Vector3i CellOf(const Eigen::Vector3d& p, double cell) {
    return {static_cast<int>(std::floor(p.x() / cell)),
            static_cast<int>(std::floor(p.y() / cell)),
            static_cast<int>(std::floor(p.z() / cell))};
  }
  // 21 bits per coordinate (cells are at least twice a radius; bodies span < 2^20 cells).
  static std::uint64_t Key(const Eigen::Vector3i& c) {
    auto part = [](int v) { return static_cast<std::uint64_t>(v + (1 << 20)) & 0x1FFFFFu; };
    return part(c.x()) | (part(c.y()) << 21) | (part(c.z()) << 42);
  }

  std::map<int, Level> levels_;
};

}  // namespace celestim
