#include "ruler_footprint.h"

#include <array>
#include <cmath>

namespace rmc::vision::detail {

namespace {

// The direction in ruler coordinates of the ray through normalised image point (x, y): R (x, y, 1). It is linear
// in (x, y), so interpolating directions bilinearly is interpolating the image point bilinearly.
Eigen::Vector3d Direction(const Eigen::Matrix3d& R, const Eigen::Vector2d& normalised) {
  return R.col(0) * normalised.x() + R.col(1) * normalised.y() + R.col(2);
}

// Where a ray from `origin` along `direction` meets the ruler plane z = 0; false if it never does (NaN rays fail
// the comparison too).
bool HitPlane(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, Eigen::Vector2d* point) {
  if (!(direction.z() < 0.0)) return false;
  const double t = -origin.z() / direction.z();
  *point = Eigen::Vector2d(origin.x() + t * direction.x(), origin.y() + t * direction.y());
  return true;
}

struct CornerRow {
  std::vector<Eigen::Vector3d> directions;
  std::vector<Eigen::Vector2d> points;
  std::vector<char> hit;
};

void FillCornerRow(const CornerGrid& grid, int row, const Eigen::Isometry3d& X, CornerRow* out) {
  const Eigen::Matrix3d R = X.linear();
  const Eigen::Vector3d origin = X.translation();
  out->directions.resize(static_cast<std::size_t>(grid.columns));
  out->points.resize(static_cast<std::size_t>(grid.columns));
  out->hit.resize(static_cast<std::size_t>(grid.columns));
  for (int column = 0; column < grid.columns; ++column) {
    const std::size_t i = static_cast<std::size_t>(column);
    out->directions[i] = Direction(R, (*grid.rays)[static_cast<std::size_t>(row) * grid.columns + i]);
    out->hit[i] = HitPlane(origin, out->directions[i], &out->points[i]) ? 1 : 0;
  }
}

// Point samples at the centres of supersample x supersample equal sub-pixels of the pixel whose corner directions
// are d00 (top left), d10, d01, d11.
double SupersampledReflectance(const RulerSpec& ruler, const Eigen::Vector3d& origin, const Eigen::Vector3d& d00,
                               const Eigen::Vector3d& d10, const Eigen::Vector3d& d01, const Eigen::Vector3d& d11,
                               int supersample) {
  double sum = 0.0;
  const double step = 1.0 / supersample;
  for (int b = 0; b < supersample; ++b) {
    const double fv = (b + 0.5) * step;
    const Eigen::Vector3d left = d00 + fv * (d01 - d00);
    const Eigen::Vector3d right = d10 + fv * (d11 - d10);
    for (int a = 0; a < supersample; ++a) {
      const double fu = (a + 0.5) * step;
      Eigen::Vector2d point;
      if (HitPlane(origin, left + fu * (right - left), &point)) sum += ReflectanceAt(ruler, point.x(), point.y());
    }
  }
  return sum * step * step;
}

// True, with the reflectance, when the pixel with these corners (on the ruler plane, in order around it) sees one
// surface only: its four corners see the same reflectance and so does its mean over the area. (No feature of the
// ruler is smaller than a pixel, so none can hide inside one without reaching a corner; a mixture averaging to
// exactly a corner's level is a coincidence of measure zero, and would cost only the sub-pixel refinement.)
bool UniformPixel(const RulerSpec& ruler, const Eigen::Vector2d& p00, const Eigen::Vector2d& p10,
                  const Eigen::Vector2d& p11, const Eigen::Vector2d& p01, bool all_hit, double* reflectance) {
  if (!all_hit) return false;
  const double level = ReflectanceAt(ruler, p00.x(), p00.y());
  if (ReflectanceAt(ruler, p10.x(), p10.y()) != level || ReflectanceAt(ruler, p11.x(), p11.y()) != level ||
      ReflectanceAt(ruler, p01.x(), p01.y()) != level) {
    return false;
  }
  if (MeanReflectanceOverQuad(ruler, {p00, p10, p11, p01}) != level) return false;
  *reflectance = level;
  return true;
}

}  // namespace

void AccumulateReflectance(const RulerSpec& ruler, const CornerGrid& grid, const Eigen::Isometry3d& X_ruler_camera,
                           AntiAliasing anti_aliasing, int supersample, int subpixels, float weight, cv::Mat* sum) {
  const Eigen::Vector3d origin = X_ruler_camera.translation();
  const int n = subpixels;
  const double step = 1.0 / n;
  // Directions and ruler-plane points of the (n + 1) x (n + 1) sub-pixel corners of one pixel, interpolated
  // bilinearly between its corner directions (exact in the normalised image plane, see Direction()).
  std::vector<Eigen::Vector3d> directions(static_cast<std::size_t>((n + 1) * (n + 1)));
  std::vector<Eigen::Vector2d> points(directions.size());
  std::vector<char> hit(directions.size());
  double uniform = 0.0;
  CornerRow upper, lower;
  FillCornerRow(grid, 0, X_ruler_camera, &upper);
  for (int row = 0; row + 1 < grid.rows; ++row) {
    FillCornerRow(grid, row + 1, X_ruler_camera, &lower);
    for (int column = 0; column + 1 < grid.columns; ++column) {
      const std::size_t i = static_cast<std::size_t>(column);
      const Eigen::Vector3d &d00 = upper.directions[i], &d10 = upper.directions[i + 1];
      const Eigen::Vector3d &d01 = lower.directions[i], &d11 = lower.directions[i + 1];
      if (n > 1 && anti_aliasing == AntiAliasing::kAreaCoverage &&
          UniformPixel(ruler, upper.points[i], upper.points[i + 1], lower.points[i + 1], lower.points[i],
                       upper.hit[i] && upper.hit[i + 1] && lower.hit[i] && lower.hit[i + 1], &uniform)) {
        // Most pixels see one surface only: their sub-pixels all have its reflectance, no need to cut them up.
        for (int b = 0; b < n; ++b) {
          float* out = sum->ptr<float>(row * n + b) + static_cast<std::ptrdiff_t>(column) * n;
          for (int a = 0; a < n; ++a) out[a] += weight * static_cast<float>(uniform);
        }
        continue;
      }
      if (n == 1) {
        // The pixel itself: its corners are the table's.
        points = {upper.points[i], upper.points[i + 1], lower.points[i], lower.points[i + 1]};
        hit = {upper.hit[i], upper.hit[i + 1], lower.hit[i], lower.hit[i + 1]};
        directions = {d00, d10, d01, d11};
      } else {
        for (int b = 0; b <= n; ++b) {
          const Eigen::Vector3d left = d00 + (b * step) * (d01 - d00);
          const Eigen::Vector3d right = d10 + (b * step) * (d11 - d10);
          for (int a = 0; a <= n; ++a) {
            const std::size_t k = static_cast<std::size_t>(b * (n + 1) + a);
            directions[k] = left + (a * step) * (right - left);
            hit[k] = HitPlane(origin, directions[k], &points[k]) ? 1 : 0;
          }
        }
      }
      for (int b = 0; b < n; ++b) {
        float* out = sum->ptr<float>(row * n + b) + static_cast<std::ptrdiff_t>(column) * n;
        for (int a = 0; a < n; ++a) {
          const std::size_t k00 = static_cast<std::size_t>(b * (n + 1) + a), k10 = k00 + 1;
          const std::size_t k01 = k00 + static_cast<std::size_t>(n + 1), k11 = k01 + 1;
          double reflectance = 0.0;
          if (anti_aliasing == AntiAliasing::kAreaCoverage) {
            if (hit[k00] && hit[k10] && hit[k01] && hit[k11]) {
              reflectance = MeanReflectanceOverQuad(ruler, {points[k00], points[k10], points[k11], points[k01]});
            }
          } else {
            reflectance = SupersampledReflectance(ruler, origin, directions[k00], directions[k10], directions[k01],
                                                  directions[k11], supersample);
          }
          out[a] += weight * static_cast<float>(reflectance);
        }
      }
    }
    std::swap(upper, lower);
  }
}

}  // namespace rmc::vision::detail
