// Exact distances: tangency, corners, rims and depths, against hand-computed values.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "lspbd/core/geometry.hpp"

using namespace lspbd;
using Eigen::Vector3d;

TEST(Geometry, CylinderSideCapRimAndInside) {
  const Cylinder c{Vector3d(1, 2, 3), Vector3d::UnitX(), 20.0, 200.0};  // axis along x, caps at x = 1 +- 100
  EXPECT_NEAR(signed_distance(c, Vector3d(1, 22, 3)), 0.0, 1e-12);      // tangent to the side
  EXPECT_NEAR(signed_distance(c, Vector3d(51, 2, 3 + 50)), 30.0, 1e-12);
  EXPECT_NEAR(signed_distance(c, Vector3d(111, 2, 3)), 10.0, 1e-12);      // beyond the cap, on the axis
  EXPECT_NEAR(signed_distance(c, Vector3d(104, 2 + 24, 3)), 5.0, 1e-12);  // beyond the rim: hypot(3, 4)
  EXPECT_NEAR(signed_distance(c, Vector3d(1, 2, 3)), -20.0, 1e-12);       // centre: depth = radius
  EXPECT_NEAR(signed_distance(c, Vector3d(95, 2, 3)), -6.0, 1e-12);       // near a cap: its depth
  // A tilted axis gives the same distances in its own frame.
  const Vector3d axis = Vector3d(1, 1, 0).normalized();
  const Cylinder t{Vector3d::Zero(), axis, 5.0, 10.0};
  const Vector3d side = Vector3d(0, 0, 1);
  EXPECT_NEAR(signed_distance(t, 2.0 * axis + 9.0 * side), 4.0, 1e-12);
}

TEST(Geometry, CuboidFacesEdgesCornersAndRotation) {
  const Cuboid b{Vector3d(0, 0, 0), Vector3d(200, 40, 80), Eigen::Matrix3d::Identity()};
  EXPECT_NEAR(signed_distance(b, Vector3d(0, 20, 0)), 0.0, 1e-12);  // on a face
  EXPECT_NEAR(signed_distance(b, Vector3d(0, 25, 0)), 5.0, 1e-12);
  EXPECT_NEAR(signed_distance(b, Vector3d(0, 23, 44)), 5.0, 1e-12);                // edge: hypot(3, 4)
  EXPECT_NEAR(signed_distance(b, Vector3d(102, 22, 42)), std::sqrt(12.0), 1e-12);  // corner
  EXPECT_NEAR(signed_distance(b, Vector3d(0, 0, 0)), -20.0, 1e-12);                // smallest half-size
  EXPECT_NEAR(signed_distance(b, Vector3d(0, 15, 35)), -5.0, 1e-12);
  // Rotated 90 deg about x: its 40 mm edge now lies along z.
  Cuboid r = b;
  r.rotation = Eigen::AngleAxisd(M_PI / 2, Vector3d::UnitX()).toRotationMatrix();
  EXPECT_NEAR(signed_distance(r, Vector3d(0, 0, 25)), 5.0, 1e-12);
  EXPECT_NEAR(signed_distance(r, Vector3d(0, 45, 0)), 5.0, 1e-12);
}

TEST(Geometry, SphereAndInflationByTheTool) {
  const Sphere s{Vector3d(1, 1, 1), 10.0};
  EXPECT_NEAR(signed_distance(s, Vector3d(1, 1, 21)), 10.0, 1e-12);
  EXPECT_NEAR(signed_distance(s, Vector3d(1, 1, 1)), -10.0, 1e-12);
  // A tool of radius 60 touches the 20 mm cylinder exactly at 80 mm from its axis.
  const Obstacle o{"cyl", Cylinder{Vector3d::Zero(), Vector3d::UnitX(), 20.0, 200.0}};
  EXPECT_NEAR(signed_distance(o, Vector3d(0, 80, 0)) - 60.0, 0.0, 1e-12);
}

TEST(Geometry, Boundary) {
  const Boundary b{Vector3d(-1, -1, -1), Vector3d(1, 1, 1)};
  EXPECT_TRUE(b.contains(Vector3d(1, 0, -1)));
  EXPECT_FALSE(b.contains(Vector3d(1.0001, 0, 0)));
}
