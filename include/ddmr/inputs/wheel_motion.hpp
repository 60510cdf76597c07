// Both wheels' reference motion at one time: what a velocity profile or a path follower asks the
// speed controller for (profile.hpp, follower.hpp).
#pragma once

namespace ddmr {

/// Both wheels' speeds (rad/s), accelerations (rad/s^2) and jerks (rad/s^3) at one time.
struct WheelMotion {
  double w_right = 0.0, w_left = 0.0;
  double a_right = 0.0, a_left = 0.0;
  double j_right = 0.0, j_left = 0.0;
};

}  // namespace ddmr
