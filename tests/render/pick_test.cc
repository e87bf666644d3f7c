// SPDX-License-Identifier: BSD-3-Clause
// Picking (render/pick.h): the ray under a pixel goes through what projects there, and meets the
// nearest primitive at its surface.
#include "render/pick.h"

#include <gtest/gtest.h>

namespace phd::render {
namespace {

DrawItem item(physics::Geometry::Kind kind, const Eigen::Vector3d& at, const Eigen::Vector3d& scale, int link) {
  DrawItem it;
  it.kind = kind;
  it.world_from_shape = Eigen::Translation3d(at) * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ());
  it.scale = scale;
  it.link = link;
  return it;
}

TEST(Pick, PixelRayIsTheInverseOfProjectToPixel) {
  Camera cam;
  const Eigen::Vector3d p(0.3, 0.2, 0.5);
  const Eigen::Vector3d px = project_to_pixel(cam, 640, 480, p);
  const Ray r = pixel_ray(cam, 640, 480, px.x(), px.y());
  EXPECT_NEAR(r.direction.norm(), 1.0, 1e-12);
  const Eigen::Vector3d to_p = p - r.origin_m;
  EXPECT_NEAR((to_p - to_p.dot(r.direction) * r.direction).norm(), 0.0, 1e-9);  // p lies on the ray
  EXPECT_GT(to_p.dot(r.direction), 0.0);
}

TEST(Pick, NearestPrimitiveIsHitAtItsSurface) {
  Scene s;
  s.items.push_back(item(physics::Geometry::Kind::Box, {3.0, 0, 0}, {0.4, 0.4, 0.4}, 1));
  s.items.push_back(item(physics::Geometry::Kind::Sphere, {2.0, 0, 0}, Eigen::Vector3d::Constant(0.25), 2));
  s.items.push_back(item(physics::Geometry::Kind::Cylinder, {2.0, 1.0, 0}, {0.1, 0.1, 1.0}, 3));
  const Ray along_x{Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX()};
  const auto hit = ray_hit(s, along_x);
  ASSERT_TRUE(hit);
  EXPECT_EQ(s.items[hit->item].link, 2);
  EXPECT_NEAR(hit->distance_m, 1.75, 1e-12);
  EXPECT_NEAR(hit->point_m.x(), 1.75, 1e-12);
  // The cylinder's side (radius 0.1 about the vertical line x = 2, y = 1).
  const auto side = ray_hit(s, Ray{{0.0, 1.0, 0.2}, Eigen::Vector3d::UnitX()});
  ASSERT_TRUE(side);
  EXPECT_EQ(s.items[side->item].link, 3);
  EXPECT_NEAR(side->distance_m, 1.9, 1e-12);
  // Past its caps (length 1: z in [-0.5, 0.5]) it is missed.
  EXPECT_FALSE(ray_hit(s, Ray{{0.0, 1.0, 0.7}, Eigen::Vector3d::UnitX()}));
  // The box, rotated 0.3 rad about z: entered through a face 0.2 / cos(0.3) from its centre.
  s.items.erase(s.items.begin() + 1);
  const auto box = ray_hit(s, along_x);
  ASSERT_TRUE(box);
  EXPECT_NEAR(box->distance_m, 3.0 - 0.2 / std::cos(0.3), 1e-12);
  EXPECT_FALSE(ray_hit(s, Ray{Eigen::Vector3d::Zero(), -Eigen::Vector3d::UnitX()})) << "behind the origin";
}

TEST(Pick, RayMeetsAPlaneInFrontOnly) {
  const Ray r{Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ()};
  const auto p = ray_plane(r, {5.0, 5.0, 2.0}, Eigen::Vector3d::UnitZ());
  ASSERT_TRUE(p);
  EXPECT_NEAR((*p - Eigen::Vector3d(0, 0, 2.0)).norm(), 0.0, 1e-12);
  EXPECT_FALSE(ray_plane(r, {0, 0, -1.0}, Eigen::Vector3d::UnitZ()));
  EXPECT_FALSE(ray_plane(r, {0, 0, 1.0}, Eigen::Vector3d::UnitX()));
}

}  // namespace
}  // namespace phd::render
