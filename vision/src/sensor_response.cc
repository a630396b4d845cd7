#include "sensor_response.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <opencv2/imgproc.hpp>

namespace rmc::vision::detail {

namespace {

bool Covers(const Occluder& occluder, double u, double v) {
  const double du = u - occluder.centre_px.x();
  const double dv = v - occluder.centre_px.y();
  if (occluder.shape == Occluder::Shape::kDisc) return du * du + dv * dv <= occluder.radius_px * occluder.radius_px;
  return std::abs(du) <= occluder.half_size_px.x() && std::abs(dv) <= occluder.half_size_px.y();
}

// Poisson(mean) photo-electrons. Above a few dozen electrons the normal distribution with the same mean and
// variance is indistinguishable from it at 8 bits, and far cheaper than a Poisson draw per pixel.
double ShotNoisy(double mean, std::mt19937_64* random, std::normal_distribution<double>* normal) {
  if (mean <= 0.0) return 0.0;
  constexpr double kNormalFrom = 64.0;
  if (mean >= kNormalFrom) return mean + std::sqrt(mean) * (*normal)(*random);
  std::poisson_distribution<int> poisson(mean);
  return poisson(*random);
}

// cos^n of the angle off the axis, where cos^2 = 1 / (1 + x^2 + y^2); the natural cos^4 without a pow() per pixel.
double Falloff(double radius2, double power) {
  if (power == 0.0) return 1.0;
  const double cos2 = 1.0 / (1.0 + radius2);
  if (power == 4.0) return cos2 * cos2;
  return std::pow(cos2, 0.5 * power);
}

}  // namespace

cv::Mat DefocusToPixels(const cv::Mat& reflectance, int subpixels, double blur_sigma_px) {
  cv::Mat blurred = reflectance;
  if (blur_sigma_px > 0.0) {
    const double sigma = blur_sigma_px * subpixels;
    cv::GaussianBlur(reflectance, blurred, cv::Size(0, 0), sigma, sigma, cv::BORDER_REFLECT);
  }
  if (subpixels == 1) return blurred;
  // Each pixel integrates the blurred irradiance over its area: the mean of its sub-pixels (INTER_AREA with an
  // integer factor is exactly that block mean).
  cv::Mat pixels;
  cv::resize(blurred, pixels, cv::Size(reflectance.cols / subpixels, reflectance.rows / subpixels), 0.0, 0.0,
             cv::INTER_AREA);
  return pixels;
}

void ExposeAndReadOut(const CameraModel& camera, const RenderOptions& options, const cv::Mat& reflectance,
                      const std::vector<float>& centre_radius2, int margin, uint64_t seed, cv::Mat* expected_grey,
                      cv::Mat* image) {
  const double exposure_s = options.exposure_s.value_or(camera.exposure_s);
  // Electrons of a reflectance-1 surface on the axis: white_grey at the camera's exposure, scaled by the exposure.
  const double white_electrons = options.white_grey / 255.0 * camera.full_well_electrons * exposure_s /
                                 camera.exposure_s;
  const double grey_per_electron = options.gain * 255.0 / camera.full_well_electrons;

  // Light: reflectance x the off-axis falloff x the illumination.
  cv::Mat electrons(reflectance.size(), CV_32FC1);
  for (int row = 0; row < reflectance.rows; ++row) {
    const float* in = reflectance.ptr<float>(row);
    float* out = electrons.ptr<float>(row);
    const float* radius2 = centre_radius2.data() + static_cast<std::size_t>(row) * reflectance.cols;
    for (int column = 0; column < reflectance.cols; ++column) {
      const double falloff = Falloff(radius2[column], options.vignetting_power);
      out[column] = static_cast<float>(in[column] * falloff * white_electrons);
    }
  }
  const cv::Mat on_sensor = electrons(cv::Rect(margin, margin, camera.width_px, camera.height_px));

  *expected_grey = cv::Mat(camera.height_px, camera.width_px, CV_32FC1);
  *image = cv::Mat(camera.height_px, camera.width_px, CV_8UC1);
  std::mt19937_64 random(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double read_noise_grey = options.read_noise_grey.value_or(camera.read_noise_grey);
  for (int v = 0; v < camera.height_px; ++v) {
    const float* in = on_sensor.ptr<float>(v);
    float* expected = expected_grey->ptr<float>(v);
    unsigned char* pixel = image->ptr<unsigned char>(v);
    for (int u = 0; u < camera.width_px; ++u) {
      double mean_electrons = in[u];
      for (const Occluder& occluder : options.occluders) {
        if (Covers(occluder, u, v)) {
          mean_electrons = std::max(0.0, (occluder.grey - camera.black_level_grey) / grey_per_electron);
        }
      }
      expected[u] = static_cast<float>(camera.black_level_grey + grey_per_electron * mean_electrons);
      double collected = options.shot_noise ? ShotNoisy(mean_electrons, &random, &normal) : mean_electrons;
      collected = std::clamp(collected, 0.0, camera.full_well_electrons);  // the well saturates
      double grey = camera.black_level_grey + grey_per_electron * collected;
      if (read_noise_grey > 0.0) grey += read_noise_grey * normal(random);
      pixel[u] = static_cast<unsigned char>(std::clamp(std::floor(grey + 0.5), 0.0, 255.0));
    }
  }
}

}  // namespace rmc::vision::detail
