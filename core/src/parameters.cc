#include "rmc/core/parameters.h"

#include <stdexcept>
#include <string>

namespace rmc {

const char* UnitSymbol(ParameterUnit unit) { return unit == ParameterUnit::kMetre ? "m" : "rad"; }

namespace {

std::string Indexed(const char* symbol, int index) { return std::string(symbol) + "[" + std::to_string(index) + "]"; }

}  // namespace

std::vector<ParameterInfo> DescribeGeometry(const RobotModel& model) {
  const int n = model.num_joints();
  const bool standard = model.convention == Convention::kStandardDH;
  std::vector<ParameterInfo> out;
  out.reserve(GeometrySize(n));
  for (int i = 0; i < n; ++i) {
    const Link& link = model.links[i];
    // Standard DH: every value of link i carries index i (1-based). Modified DH (Craig): the values before the
    // joint rotation (alpha, a, beta) belong to the previous link, i - 1.
    const int joint = i + 1;
    const int normal = standard ? joint : joint - 1;
    out.push_back({Indexed("theta", joint), ParameterUnit::kRadian, LinkValueIndex(i, LinkValue::kThetaOffset), true});
    out.push_back({Indexed("d", joint), ParameterUnit::kMetre, LinkValueIndex(i, LinkValue::kD), link.d_is_parameter});
    out.push_back({Indexed("a", normal), ParameterUnit::kMetre, LinkValueIndex(i, LinkValue::kA), true});
    out.push_back({Indexed("alpha", normal), ParameterUnit::kRadian, LinkValueIndex(i, LinkValue::kAlpha), true});
    out.push_back(
        {Indexed("beta", normal), ParameterUnit::kRadian, LinkValueIndex(i, LinkValue::kBeta), link.beta_is_parameter});
  }
  out.push_back({standard ? "flange.a" : Indexed("a", n), ParameterUnit::kMetre, FlangeAIndex(n), !standard});
  out.push_back(
      {standard ? "flange.alpha" : Indexed("alpha", n), ParameterUnit::kRadian, FlangeAlphaIndex(n), !standard});
  const char* components[] = {"x", "y", "z", "roll", "pitch", "yaw"};
  for (int k = 0; k < 6; ++k) {
    out.push_back({std::string("base.") + components[k], k < 3 ? ParameterUnit::kMetre : ParameterUnit::kRadian,
                   BaseIndex(n, k), model.base_is_parameter});
  }
  for (int k = 0; k < 6; ++k) {
    out.push_back({std::string("tool.") + components[k], k < 3 ? ParameterUnit::kMetre : ParameterUnit::kRadian,
                   ToolIndex(n, k), model.tool_is_parameter});
  }
  return out;
}

std::vector<int> ModelParameterIndices(const RobotModel& model) {
  std::vector<int> out;
  for (const ParameterInfo& info : DescribeGeometry(model)) {
    if (info.is_model_parameter) out.push_back(info.index);
  }
  return out;
}

int FindGeometryIndex(const RobotModel& model, const std::string& name) {
  for (const ParameterInfo& info : DescribeGeometry(model)) {
    if (info.name == name) return info.index;
  }
  throw std::invalid_argument("robot '" + model.name + "' (" + ConventionName(model.convention) +
                              ") has no parameter named '" + name + "'");
}

std::vector<double> PackGeometry(const RobotModel& model) {
  const int n = model.num_joints();
  std::vector<double> g(GeometrySize(n), 0.0);
  for (int i = 0; i < n; ++i) {
    const Link& link = model.links[i];
    g[LinkValueIndex(i, LinkValue::kThetaOffset)] = link.theta_offset;
    g[LinkValueIndex(i, LinkValue::kD)] = link.d;
    g[LinkValueIndex(i, LinkValue::kA)] = link.a;
    g[LinkValueIndex(i, LinkValue::kAlpha)] = link.alpha;
    g[LinkValueIndex(i, LinkValue::kBeta)] = link.beta;
  }
  g[FlangeAIndex(n)] = model.flange_a;
  g[FlangeAlphaIndex(n)] = model.flange_alpha;
  const RigidTransformParameters* transforms[] = {&model.base, &model.tool};
  for (int t = 0; t < 2; ++t) {
    const RigidTransformParameters& p = *transforms[t];
    const double values[] = {p.x, p.y, p.z, p.roll, p.pitch, p.yaw};
    for (int k = 0; k < 6; ++k) g[t == 0 ? BaseIndex(n, k) : ToolIndex(n, k)] = values[k];
  }
  return g;
}

void UnpackGeometry(const std::vector<double>& g, RobotModel* model) {
  const int n = model->num_joints();
  if (static_cast<int>(g.size()) != GeometrySize(n)) {
    throw std::invalid_argument("geometry vector of " + std::to_string(g.size()) + " values for a robot of " +
                                std::to_string(n) + " joints (expected " + std::to_string(GeometrySize(n)) + ")");
  }
  for (int i = 0; i < n; ++i) {
    Link& link = model->links[i];
    link.theta_offset = g[LinkValueIndex(i, LinkValue::kThetaOffset)];
    link.d = g[LinkValueIndex(i, LinkValue::kD)];
    link.a = g[LinkValueIndex(i, LinkValue::kA)];
    link.alpha = g[LinkValueIndex(i, LinkValue::kAlpha)];
    link.beta = g[LinkValueIndex(i, LinkValue::kBeta)];
  }
  model->flange_a = g[FlangeAIndex(n)];
  model->flange_alpha = g[FlangeAlphaIndex(n)];
  RigidTransformParameters* transforms[] = {&model->base, &model->tool};
  for (int t = 0; t < 2; ++t) {
    RigidTransformParameters& p = *transforms[t];
    double* values[] = {&p.x, &p.y, &p.z, &p.roll, &p.pitch, &p.yaw};
    for (int k = 0; k < 6; ++k) *values[k] = g[t == 0 ? BaseIndex(n, k) : ToolIndex(n, k)];
  }
}

}  // namespace rmc
