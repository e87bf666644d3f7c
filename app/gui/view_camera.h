// SPDX-License-Identifier: BSD-3-Clause
// The 3D view's camera under the mouse: orbit about the target (left drag), pan in the view plane
// (right or middle drag), zoom towards the target (wheel), and follow (the target tracks a point, e.g.
// the rigs' centre, keeping the eye's offset). Starts from, and resets to, the experiment's camera.
#pragma once

#include "render/scene.h"

namespace phd::gui {

class ViewCamera {
 public:
  void reset(const render::Camera& from);          // the experiment's camera
  render::Camera camera() const;
  // Mouse motion in pixels over a view of height_px (x right, y down).
  void orbit(double dx_px, double dy_px);
  void pan(double dx_px, double dy_px, double height_px);
  void zoom(double wheel_steps);                   // > 0: closer
  void follow(const Eigen::Vector3d& point_m);     // moves the target (and the eye with it) to the point

  double distance_m() const { return distance_m_; }
  double yaw_rad() const { return yaw_rad_; }
  double pitch_rad() const { return pitch_rad_; }

 private:
  render::Camera base_{};
  Eigen::Vector3d target_m_ = Eigen::Vector3d::Zero();
  double yaw_rad_ = 0.0, pitch_rad_ = 0.0, distance_m_ = 1.0;  // eye = target + distance (spherical)
};

}  // namespace phd::gui
