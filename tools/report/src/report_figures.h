// The report's plots, each an inline SVG document drawn from ReportData with the plotting module (plot/).
#pragma once

#include <string>

#include "rmc/report/report_data.h"

namespace rmc::report {

enum class View { kTop, kSide };  // x-y, x-z

// Figure 1: joint origins of the robot at each placement's reference image, the rulers and the camera paths.
std::string PlacementViewSvg(const ReportData& data, View view);
// Figure 2: RMS residual per placement before and after (component 0 along, 1 across, 2 distance), and histograms.
std::string ResidualBarsSvg(const ReportData& data, int component);
std::string ResidualHistogramSvg(const ReportData& data, int component, bool after);
// Figure 3: identified deviations with their 95 % intervals; lengths (um) or angles (urad).
std::string DeviationSvg(const ReportData& data, bool lengths);
// Figure 4: singular values (log) with the cut-off.
std::string SpectrumSvg(const ReportData& data);
// Figure 5: correlation of the identified parameters.
std::string CorrelationSvg(const ReportData& data);
// Figure 6: validation error per configuration and RMS / max per gauge alignment, against the repeatability.
std::string ValidationPosesSvg(const ReportData& data);
std::string ValidationSummarySvg(const ReportData& data);

// "along", "across", "distance".
const char* ComponentName(int component);

}  // namespace rmc::report
