// Deviations of a real robot's geometry from its nominal one: read from a table, drawn at random, applied.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "rmc/core/robot_model.h"

namespace rmc {

struct Deviation {
  std::string parameter;  // a name of DescribeGeometry ("theta[2]", "tool.x", ...)
  double value = 0.0;     // m or rad
};

// Reads one column of a CSV table with a header row whose first column is "parameter" (rows starting with '#' are
// comments), such as shared/reference/seed-tables.csv. `scale` converts the table's unit to SI (1e-6 for the
// paper's micro-units). Throws std::runtime_error naming the file, line and column on any malformed row.
std::vector<Deviation> LoadDeviationTable(const std::string& path, const std::string& column, double scale);

// Sizes (one standard deviation) of seeded Gaussian deviations per kind of parameter.
struct RandomDeviationSizes {
  double length_m = 1e-4;   // d, a, and base/tool translations
  double angle_rad = 1e-4;  // theta offsets, alpha, beta, and base/tool rotations
};

// Deviations of every model parameter of `model` (ModelParameterIndices), reproducible from the seed.
std::vector<Deviation> RandomDeviations(const RobotModel& model, const RandomDeviationSizes& sizes, uint64_t seed);

// nominal + deviations, by name; throws std::invalid_argument for a name the model does not have.
RobotModel ApplyDeviations(const RobotModel& nominal, const std::vector<Deviation>& deviations);

// actual - nominal for every geometry value (in geometry-vector order; parameters.h).
std::vector<double> GeometryDifference(const RobotModel& actual, const RobotModel& nominal);

}  // namespace rmc
