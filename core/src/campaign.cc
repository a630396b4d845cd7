#include "rmc/core/campaign.h"

namespace rmc {

Frame<double> TaughtCameraPose(const RulerPlacement& placement, const Frame<double>& X_world_ruler) {
  // In ruler coordinates: tilt about the ruler's x, then y axis, of a camera that looks straight down (Rx(pi):
  // camera z = -ruler z, camera x = ruler x), rolled about its own optical axis.
  Frame<double> X_ruler_camera;
  X_ruler_camera.RotateLocal(Axis::kX, MakeCosSin(placement.camera_tilt_x_rad));
  X_ruler_camera.RotateLocal(Axis::kY, MakeCosSin(placement.camera_tilt_y_rad));
  X_ruler_camera.RotateLocal(Axis::kX, MakeCosSin(3.14159265358979323846));
  X_ruler_camera.RotateLocal(Axis::kZ, MakeCosSin(placement.camera_roll_rad));
  // Back off along the optical axis so that it pierces the ruler at graduation 0, the origin.
  X_ruler_camera.p = -placement.standoff_m * X_ruler_camera.R.col(2);
  return X_world_ruler * X_ruler_camera;
}

}  // namespace rmc
