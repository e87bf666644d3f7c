// SPDX-License-Identifier: BSD-3-Clause
#include "app/gui/view_camera.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace phd::gui {
namespace {
constexpr double kOrbitRadPerPx = 0.008;
constexpr double kPitchLimit_rad = 1.55;      // just short of straight down or up
constexpr double kZoomPerStep = 0.9;          // distance factor per wheel step
constexpr double kMinDistance_m = 0.05, kMaxDistance_m = 40.0;
}  // namespace

void ViewCamera::reset(const render::Camera& from) {
  base_ = from;
  target_m_ = from.target_m;
  const Eigen::Vector3d off = from.eye_m - from.target_m;  // z up (the scene's convention)
  distance_m_ = std::clamp(off.norm(), kMinDistance_m, kMaxDistance_m);
  yaw_rad_ = std::atan2(off.y(), off.x());
  pitch_rad_ = std::asin(std::clamp(off.z() / std::max(off.norm(), 1e-9), -1.0, 1.0));
}

render::Camera ViewCamera::camera() const {
  render::Camera c = base_;
  const Eigen::Vector3d dir(std::cos(pitch_rad_) * std::cos(yaw_rad_), std::cos(pitch_rad_) * std::sin(yaw_rad_),
                            std::sin(pitch_rad_));
  c.target_m = target_m_;
  c.eye_m = target_m_ + distance_m_ * dir;
  c.up = Eigen::Vector3d::UnitZ();
  return c;
}

void ViewCamera::orbit(double dx_px, double dy_px) {
  yaw_rad_ = std::remainder(yaw_rad_ - dx_px * kOrbitRadPerPx, 2.0 * std::numbers::pi);
  pitch_rad_ = std::clamp(pitch_rad_ + dy_px * kOrbitRadPerPx, -kPitchLimit_rad, kPitchLimit_rad);
}

void ViewCamera::pan(double dx_px, double dy_px, double height_px) {
  const render::Camera c = camera();
  const Eigen::Vector3d forward = (c.target_m - c.eye_m).normalized();
  const Eigen::Vector3d right = forward.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d up = right.cross(forward);
  // A pixel at the target's depth spans 2 d tan(fov/2) / height metres: the grabbed point stays under the mouse.
  const double m_per_px = 2.0 * distance_m_ * std::tan(c.fov_y_deg * std::numbers::pi / 360.0) / std::max(height_px, 1.0);
  target_m_ += (-dx_px * right + dy_px * up) * m_per_px;
}

void ViewCamera::zoom(double wheel_steps) {
  distance_m_ = std::clamp(distance_m_ * std::pow(kZoomPerStep, wheel_steps), kMinDistance_m, kMaxDistance_m);
}

void ViewCamera::follow(const Eigen::Vector3d& point_m) { target_m_ = point_m; }

}  // namespace phd::gui
