// A square matrix as coloured cells (the correlation matrix), rows and columns named, with its colour scale.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

namespace rmc::plot {

// Values from -1 to +1 (DivergingColour); each cell's tooltip gives "row / column: value".
// Throws std::invalid_argument when names and matrix disagree in size.
std::string HeatMapSvg(const std::string& title, const std::vector<std::string>& names, const Eigen::MatrixXd& matrix,
                       double cell_px = 16.0);

}  // namespace rmc::plot
