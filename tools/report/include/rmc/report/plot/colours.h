// The report's colours: a few distinct ones for series, and the diverging map of the correlation heat map.
#pragma once

#include <string>

namespace rmc::plot {

// Series colours that stay distinct for people with the common colour-vision deficiencies (Okabe and Ito).
inline constexpr const char* kBefore = "#d55e00";     // vermilion: before calibration, nominal model
inline constexpr const char* kAfter = "#0072b2";      // blue: after calibration
inline constexpr const char* kReference = "#009e73";  // green: truth, repeatability, cut-off
inline constexpr const char* kMuted = "#999999";      // what is not identified

// The k-th of eight distinct colours (cycling).
const char* SeriesColour(int k);

// -1 (blue) through 0 (white) to +1 (red), as "#rrggbb"; values outside are clamped, NaN is grey.
std::string DivergingColour(double value);

}  // namespace rmc::plot
