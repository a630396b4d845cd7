// The ruler plane's orientation from the lines fitted in one image, and the offsets read in that plane (the metric
// part of the ruler measurement, ruler_measurement.h). Private to the vision library.
//
// With the intrinsics known, an image line l (ideal pixels, l . (u, v, 1) = 0) is the image of every 3-D line in
// its back-projection plane, whose normal (camera frame) is m = K^T l. The graduations' edges are lines x = const
// of the ruler, all parallel to the ruler's y: their planes all contain the ruler's y direction, which is therefore
// the direction most nearly perpendicular to all their normals (the smallest eigenvector of sum m m^T; two lines
// give m1 x m2, their vanishing direction). The straight edge (y = 0) runs along the ruler's x, which lies in the
// edge's plane and is perpendicular to y: x ~ m_edge x y. The ruler's normal is z = x x y.
//
// The optical axis meets the ruler plane at c = t z_C (t: the displacement sensor's distance along the axis). The
// signed distance, in the ruler plane, from c to the ruler line seen as l is m . c / |m - (m . z) z|: exact for any
// tilt; for a perpendicular view (z = -z_C) it is t x (pixel distance) / |(fx l_u, fy l_v)|, the old conversion.
//
// Noise (docs/vision.md, "Tilted camera"): the tilt about the ruler's x axis shows only as the convergence of the
// graduations; two graduations a pitch apart determine it to ~2.5 mrad, lines at the image's sides to ~0.2 mrad.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "rmc/vision/camera_model.h"

namespace rmc::vision::detail {

// A straight line of the image in ideal pixels: the points p with normal . (p - anchor_px) = 0, `normal` a unit
// vector; the signed distance normal . (p - anchor_px) is what the line's sign means.
struct ImageLineIdeal {
  Eigen::Vector2d normal = Eigen::Vector2d::Zero();
  Eigen::Vector2d anchor_px = Eigen::Vector2d::Zero();
};

// A graduation's edge: the line x = x_m of the ruler (x_m from any fixed origin) as fitted in the image.
struct GraduationEdgeLine {
  ImageLineIdeal line;
  double x_m = 0.0;
  double angle_variance_rad2 = 1.0;  // of the fitted line's direction: weighs the lines for the ruler's y
};

// The back-projection plane's normal K^T l of the line (camera frame), scaled so that its dot product with a point X
// of the camera frame is X_z times the signed pixel distance of X's image from the line.
Eigen::Vector3d BackProjectionNormal(const CameraModel& camera, const ImageLineIdeal& line);

// The ruler's axes in the camera frame (columns x, y, z of the rotation from ruler to camera coordinates).
struct RulerOrientation {
  Eigen::Matrix3d R_camera_ruler = Eigen::Matrix3d::Identity();
  // The optical axis in ruler coordinates (unit; its z is negative: the camera looks down at the ruler).
  Eigen::Vector3d axis_in_ruler() const { return R_camera_ruler.row(2).transpose(); }
  // Angle between the optical axis and the ruler's normal.
  double tilt_rad() const;
};

// The ruler's orientation from the graduation edges (lines x = const, at least two, of two graduations) and the
// straight edge. `along_px` and `across_px` are the image directions of the ruler's +x and +y near the principal
// point (they fix the signs). The ruler's x: when the edges span `min_vanishing_span_m` or more, from the vanishing
// point of the graduations' positions along the straight edge (the 1-D perspective map of their known x, which
// measures the tilt about the ruler's y some fifty times more precisely than the next way when the span is the image's
// width); otherwise the direction in the edge's plane perpendicular to y, which gets that tilt only from the angle
// between the edge and the graduations, through the lever c_y / t. nullopt, with the reason, when the lines do not
// make a ruler seen from its front.
std::optional<RulerOrientation> OrientationFromLines(const CameraModel& camera,
                                                     const std::vector<GraduationEdgeLine>& graduation_edges,
                                                     const ImageLineIdeal& straight_edge,
                                                     const Eigen::Vector2d& along_px, const Eigen::Vector2d& across_px,
                                                     double min_vanishing_span_m,
                                                     std::string* why);

// The ruler's orientation when the optical axis in ruler coordinates is known (a plane carried over from earlier
// frames, MeasurementPrior::same_orientation): the ruler's x lies in the straight edge's back-projection plane with
// the camera-frame z component the axis gives (the image's rotation is this frame's, from its edge), and y, z follow
// from the axis. `along_px` fixes x's sign. nullopt, with the reason, when no ruler with that axis has this edge.
std::optional<RulerOrientation> OrientationFromAxis(const CameraModel& camera, const Eigen::Vector3d& axis_in_ruler,
                                                    const ImageLineIdeal& straight_edge,
                                                    const Eigen::Vector2d& along_px, std::string* why);

// The perpendicular view the measurement assumed before it estimated the tilt: ruler x and y along the image's
// `along_px` and `across_px`, the ruler's normal against the optical axis.
RulerOrientation PerpendicularOrientation(const CameraModel& camera, const Eigen::Vector2d& along_px);

// The signed distance in the ruler plane from c = distance_m z_C to the ruler line seen as `line` (positive where
// the line's signed pixel distance is), metres.
double InPlaneDistance(const CameraModel& camera, const RulerOrientation& orientation, double distance_m,
                       const ImageLineIdeal& line);

// The ideal pixel where the ruler point c + dx x_R + dy y_R appears (dx, dy metres in the ruler plane from c).
Eigen::Vector2d ProjectFromAxisPoint(const CameraModel& camera, const RulerOrientation& orientation, double distance_m,
                                     double dx_m, double dy_m);

}  // namespace rmc::vision::detail
