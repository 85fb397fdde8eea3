// Shared fixtures of the DWA gtests: an empty 4 x 4 m local costmap around the origin and a
// straight 10 m path along +x, for the planner (Scene) and for its critics and parts (CriticScene).
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "orchard_plugins/critics/trajectory_critic.h"
#include "orchard_plugins/distance_field.h"
#include "orchard_plugins/footprint.h"
#include "orchard_plugins/fusion.h"
#include "orchard_plugins/grid.h"
#include "orchard_plugins/obstacle_tracker.h"

namespace orchard_plugins {
namespace test_support {

struct Scene {
  std::vector<std::uint8_t> cells = std::vector<std::uint8_t>(80 * 80, 0);
  GridView grid;
  std::vector<double> path;
  std::vector<Obstacle> none;
  Scene() {
    grid = GridView(cells.data(), 80, 80, 0.05, -2.0, -2.0);
    for (int i = 0; i <= 200; ++i) {
      path.push_back(0.05 * i);
      path.push_back(0.0);
      path.push_back(0.0);
    }
  }
  std::size_t n() const { return path.size() / 3; }
};

GlobalPath straightPath() {
  std::vector<Pose2D> p;
  for (int i = 0; i <= 100; ++i) p.emplace_back(0.1 * i, 0.0, 0.0);
  GlobalPath g;
  g.set(p);
  return g;
}

/// A free 4 m x 4 m grid around (0, 0) and its distance field, with optional lethal cells.
struct CriticScene {
  std::vector<std::uint8_t> cells = std::vector<std::uint8_t>(80 * 80, 0);
  GridView grid{nullptr, 80, 80, 0.05, -2.0, -2.0};
  DistanceField field;
  Footprint fp;
  GlobalPath path = straightPath();
  std::vector<Obstacle> obstacles;
  CriticContext ctx;
  void lethalAt(double x, double y) {
    Cell c;
    grid.data = cells.data();
    ASSERT_TRUE(grid.worldToCell(x, y, c));
    cells[grid.index(c.x, c.y)] = cost::kLethal;
  }
  void prepare() {
    grid.data = cells.data();
    field.update(grid);
    fp.build();
    ctx.field = &field;
    ctx.footprint = &fp;
    ctx.obstacles = &obstacles;
    ctx.path = &path;
    ctx.robot_projection = path.project(0.0, 0.0);
  }
};

}  // namespace test_support
}  // namespace orchard_plugins
