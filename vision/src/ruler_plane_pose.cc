// The ruler plane's orientation from fitted image lines, and distances in that plane (ruler_plane_pose.h).
#include "ruler_plane_pose.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace rmc::vision::detail {

namespace {

constexpr double kPi = 3.14159265358979323846;

// The camera-frame direction whose image, at the principal point, runs along the ideal-pixel direction d.
Eigen::Vector3d DirectionSeenAs(const CameraModel& camera, const Eigen::Vector2d& d) {
  return Eigen::Vector3d(d.x() / camera.fx_px, d.y() / camera.fy_px, 0.0).normalized();
}

// The image direction (ideal pixels) of the 3-D direction d at the point t z_C of the optical axis.
Eigen::Vector2d ImageDirectionOnAxis(const CameraModel& camera, const Eigen::Vector3d& d) {
  return {camera.fx_px * d.x(), camera.fy_px * d.y()};
}

// The ruler's x direction (camera frame, unnormalised, either sign) from the vanishing point of the graduation
// edges' positions along the straight edge's image: s = (a X + b) / (c X + 1), X their ruler x, fitted linearly;
// X -> infinity gives s = a / c, the homogeneous point (c e0 + a e, c). nullopt when the fit is degenerate.
std::optional<Eigen::Vector3d> VanishingDirectionOfX(const CameraModel& camera,
                                                     const std::vector<GraduationEdgeLine>& graduation_edges,
                                                     const ImageLineIdeal& straight_edge) {
  const Eigen::Vector2d e0 = straight_edge.anchor_px;
  const Eigen::Vector2d e(-straight_edge.normal.y(), straight_edge.normal.x());
  const int rows = static_cast<int>(graduation_edges.size());
  Eigen::MatrixXd design(rows, 3);
  Eigen::VectorXd position(rows);
  constexpr double kUnitM = 1e-3;  // X in mm: the columns of the design matrix of similar size
  for (int i = 0; i < rows; ++i) {
    const ImageLineIdeal& line = graduation_edges[i].line;
    const double crossing = line.normal.dot(e);
    if (!(std::abs(crossing) > 0.1)) return std::nullopt;  // a graduation along the edge: not a ruler's
    const double s = line.normal.dot(line.anchor_px - e0) / crossing;
    const double x = graduation_edges[i].x_m / kUnitM;
    design.row(i) << x, 1.0, -x * s;
    position(i) = s;
  }
  const Eigen::Vector3d abc = design.colPivHouseholderQr().solve(position);
  if (!abc.allFinite()) return std::nullopt;
  const Eigen::Vector2d vanishing = abc(2) * e0 + abc(0) * e;
  const double w = abc(2);
  const Eigen::Vector3d direction((vanishing.x() - camera.cx_px * w) / camera.fx_px,
                                  (vanishing.y() - camera.cy_px * w) / camera.fy_px, w);
  if (!(direction.norm() > 0.0)) return std::nullopt;
  return direction;
}

}  // namespace

Eigen::Vector3d BackProjectionNormal(const CameraModel& camera, const ImageLineIdeal& line) {
  // l = (a, b, c) with a u + b v + c the signed pixel distance; a camera point X images at u = fx X_x / X_z + cx, so
  // l . (u, v, 1) X_z = (fx a) X_x + (fy b) X_y + (a cx + b cy + c) X_z.
  const double a = line.normal.x(), b = line.normal.y();
  const double c = -line.normal.dot(line.anchor_px);
  return {camera.fx_px * a, camera.fy_px * b, a * camera.cx_px + b * camera.cy_px + c};
}

double RulerOrientation::tilt_rad() const {
  return std::acos(std::clamp(-axis_in_ruler().z(), -1.0, 1.0));
}

std::optional<RulerOrientation> OrientationFromLines(const CameraModel& camera,
                                                     const std::vector<GraduationEdgeLine>& graduation_edges,
                                                     const ImageLineIdeal& straight_edge,
                                                     const Eigen::Vector2d& along_px, const Eigen::Vector2d& across_px,
                                                     double min_vanishing_span_m,
                                                     std::string* why) {
  if (graduation_edges.size() < 2) {
    *why = "the ruler's tilt needs at least two graduation edges";
    return std::nullopt;
  }
  // Ruler y: the unit vector most nearly in every graduation edge's back-projection plane, the planes weighted by
  // their lines' angular precision (the vanishing direction is far off the image, where an error of a line's angle
  // moves it most; a long line's angle is known better by the cube of its length).
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  double lowest_x = graduation_edges.front().x_m, highest_x = lowest_x;
  for (const GraduationEdgeLine& edge : graduation_edges) {
    lowest_x = std::min(lowest_x, edge.x_m);
    highest_x = std::max(highest_x, edge.x_m);
    const Eigen::Vector3d m = BackProjectionNormal(camera, edge.line).normalized();
    scatter += m * m.transpose() / edge.angle_variance_rad2;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(scatter);
  Eigen::Vector3d y = eigen.eigenvectors().col(0);  // eigenvalues increase: the smallest first
  if (ImageDirectionOnAxis(camera, y).dot(across_px) < 0.0) y = -y;
  // Ruler x: from the vanishing point along the edge when the graduations span enough of it, else in the straight
  // edge's plane and perpendicular to y; y then made exactly perpendicular to x (its in-image direction is the
  // graduations' angle, which the edge's long fit knows better).
  const bool wide = highest_x - lowest_x >= min_vanishing_span_m;
  const std::optional<Eigen::Vector3d> vanishing =
      wide ? VanishingDirectionOfX(camera, graduation_edges, straight_edge) : std::nullopt;
  Eigen::Vector3d x = vanishing ? *vanishing : Eigen::Vector3d(BackProjectionNormal(camera, straight_edge).cross(y));
  if (!(x.norm() > 0.0)) {
    *why = "the straight edge runs along the graduations";
    return std::nullopt;
  }
  x.normalize();
  if (ImageDirectionOnAxis(camera, x).dot(along_px) < 0.0) x = -x;
  if (vanishing) {
    y = (y - y.dot(x) * x).normalized();
  }
  const Eigen::Vector3d z = x.cross(y);
  RulerOrientation orientation;
  orientation.R_camera_ruler.col(0) = x;
  orientation.R_camera_ruler.col(1) = y;
  orientation.R_camera_ruler.col(2) = z;
  // The ruler's z points at the camera (ruler_model.h); seen edge-on or from behind, the lines are not a ruler's.
  // 80 degrees is far beyond what the fits survive (docs/vision.md): a larger tilt is a wrong fit.
  const double tilt = orientation.tilt_rad();
  if (!(tilt < 80.0 * kPi / 180.0)) {
    *why = "the fitted lines put the ruler at " + std::to_string(static_cast<int>(std::lround(tilt * 180.0 / kPi))) +
           " degrees to the image plane";
    return std::nullopt;
  }
  return orientation;
}

std::optional<RulerOrientation> OrientationFromAxis(const CameraModel& camera, const Eigen::Vector3d& axis_in_ruler,
                                                    const ImageLineIdeal& straight_edge,
                                                    const Eigen::Vector2d& along_px, std::string* why) {
  const Eigen::Vector3d a = axis_in_ruler.normalized();
  // x = cos(theta) u + sin(theta) v in the edge's plane, u its horizontal direction (u_z = 0), so that x_z, the
  // axis' x in ruler coordinates (row 2 of R_camera_ruler is the axis), is sin(theta) v_z.
  const Eigen::Vector3d m = BackProjectionNormal(camera, straight_edge).normalized();
  const Eigen::Vector3d horizontal = m.cross(Eigen::Vector3d::UnitZ());
  if (!(horizontal.norm() > 1e-9)) {
    *why = "the straight edge's plane is perpendicular to the optical axis";
    return std::nullopt;
  }
  const Eigen::Vector3d u = horizontal.normalized();
  const Eigen::Vector3d v = m.cross(u).normalized();
  const double sine = a.x() / v.z();
  if (!(std::abs(sine) < 1.0)) {
    *why = "the carried ruler plane cannot contain this frame's straight edge";
    return std::nullopt;
  }
  const double cosine = std::sqrt(1.0 - sine * sine);
  Eigen::Vector3d x = cosine * u + sine * v;
  if (ImageDirectionOnAxis(camera, x).dot(along_px) < 0.0) x = -cosine * u + sine * v;
  // The camera's z is a_x x + a_y y + a_z z; its part w off x is a_y y + a_z z, and x cross w = a_y z - a_z y.
  const Eigen::Vector3d w = Eigen::Vector3d::UnitZ() - a.x() * x;
  const Eigen::Vector3d y = (a.y() * w - a.z() * x.cross(w)).normalized();
  RulerOrientation orientation;
  orientation.R_camera_ruler.col(0) = x;
  orientation.R_camera_ruler.col(1) = y;
  orientation.R_camera_ruler.col(2) = x.cross(y);
  return orientation;
}

RulerOrientation PerpendicularOrientation(const CameraModel& camera, const Eigen::Vector2d& along_px) {
  RulerOrientation orientation;
  const Eigen::Vector3d x = DirectionSeenAs(camera, along_px);
  const Eigen::Vector3d z(0.0, 0.0, -1.0);
  orientation.R_camera_ruler.col(0) = x;
  orientation.R_camera_ruler.col(1) = z.cross(x);
  orientation.R_camera_ruler.col(2) = z;
  return orientation;
}

double InPlaneDistance(const CameraModel& camera, const RulerOrientation& orientation, double distance_m,
                       const ImageLineIdeal& line) {
  // c - s e lies on the line, e the unit vector of the ruler plane perpendicular to it: e ~ m - (m . z) z, and
  // m . (c - s e) = 0.
  const Eigen::Vector3d m = BackProjectionNormal(camera, line);
  const Eigen::Vector3d z = orientation.R_camera_ruler.col(2);
  const Eigen::Vector3d in_plane = m - m.dot(z) * z;
  return distance_m * m.z() / in_plane.norm();
}

Eigen::Vector2d ProjectFromAxisPoint(const CameraModel& camera, const RulerOrientation& orientation, double distance_m,
                                     double dx_m, double dy_m) {
  const Eigen::Vector3d p = Eigen::Vector3d(0.0, 0.0, distance_m) + dx_m * orientation.R_camera_ruler.col(0) +
                            dy_m * orientation.R_camera_ruler.col(1);
  return {camera.fx_px * p.x() / p.z() + camera.cx_px, camera.fy_px * p.y() / p.z() + camera.cy_px};
}

}  // namespace rmc::vision::detail
