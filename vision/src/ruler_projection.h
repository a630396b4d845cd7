// Intensity projections of an image onto one direction, for the first-frame detection of the ruler
// (graduation_detection.h), and the period of such a projection. Private to the vision library.
//
// Why anti-aliased: projecting the pixel lattice onto an oblique direction with nearest-bin accumulation gives the
// bins a number and a sub-bin placement of pixels that vary from bin to bin with a period of a few bins (a moire of
// the lattice). Across a graduation, whose blurred profile changes fast, that shows as a saw-tooth of several grey
// levels that splits one dip into two. Each pixel is therefore shared between the two nearest bins in proportion
// to its distance from their centres (linear interpolation, the "tent" kernel), which makes the bins' weights and
// contents smooth functions of the coordinate at any angle.
#pragma once

#include <optional>
#include <vector>

namespace rmc::vision::detail {

class Projection {
 public:
  // Bins of 1 unit covering [min_coordinate, max_coordinate] with a bin of room either side.
  Projection(double min_coordinate, double max_coordinate);

  void Add(double coordinate, double grey);
  // The weighted mean of every bin, NaN where the weight (pixels) is below min_weight.
  std::vector<double> Means(double min_weight) const;
  double MaxWeight() const;
  // The coordinate of the centre of bin `bin` (fractional bins allowed), and of the lower end of bin 0.
  double Coordinate(double bin) const { return origin_ + bin + 0.5; }
  double origin() const { return origin_; }

 private:
  double origin_ = 0.0;
  std::vector<double> sum_;
  std::vector<double> weight_;
};

// The period of a profile's repeated pattern (the graduations): the first maximum of the autocorrelation of its
// differences, after that has gone negative (past the width of one dip), that reaches at least half of the highest
// one at longer lags (not a harmonic); parabolic sub-bin refinement. NaN bins are left out. When `expected_bins` is
// given (the camera, the distance and the ruler's pitch predict it), only maxima within +-25 % of it count. nullopt
// when there is no such maximum, or it is weaker than min_correlation (of the zero-lag value), or the data span
// fewer than two periods.
std::optional<double> ProfilePeriod(const std::vector<double>& profile, double min_correlation,
                                    std::optional<double> expected_bins);

}  // namespace rmc::vision::detail
