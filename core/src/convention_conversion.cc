#include "rmc/core/convention_conversion.h"

#include <stdexcept>
#include <string>

#include "rmc/core/rigid_transform.h"

namespace rmc {

namespace {

void Require(bool condition, const std::string& message) {
  if (!condition) throw std::invalid_argument(message);
}

}  // namespace

RobotModel ToModifiedDH(const RobotModel& dh) {
  Require(dh.convention == Convention::kStandardDH, "ToModifiedDH: robot '" + dh.name + "' is not standard DH");
  const int n = dh.num_joints();
  Require(n >= 1, "ToModifiedDH: robot '" + dh.name + "' has no joints");
  Require(dh.links[n - 1].beta == 0.0 && !dh.links[n - 1].beta_is_parameter,
          "ToModifiedDH: joint " + std::to_string(n) + " of '" + dh.name +
              "' is a Hayati link; modified DH has no beta at the flange");
  RobotModel mdh = dh;
  mdh.convention = Convention::kModifiedDH;
  for (int i = 0; i < n; ++i) {
    Link& out = mdh.links[i];
    out.theta_offset = dh.links[i].theta_offset;
    out.d = dh.links[i].d;
    out.d_is_parameter = dh.links[i].d_is_parameter;
    if (i == 0) {
      out.a = out.alpha = out.beta = 0.0;
      out.beta_is_parameter = false;
    } else {
      out.a = dh.links[i - 1].a;
      out.alpha = dh.links[i - 1].alpha;
      out.beta = dh.links[i - 1].beta;
      out.beta_is_parameter = dh.links[i - 1].beta_is_parameter;
    }
  }
  mdh.flange_a = dh.links[n - 1].a;
  mdh.flange_alpha = dh.links[n - 1].alpha;
  return mdh;
}

RobotModel ToStandardDH(const RobotModel& mdh) {
  Require(mdh.convention == Convention::kModifiedDH, "ToStandardDH: robot '" + mdh.name + "' is not modified DH");
  const int n = mdh.num_joints();
  Require(n >= 1, "ToStandardDH: robot '" + mdh.name + "' has no joints");
  RobotModel dh = mdh;
  dh.convention = Convention::kStandardDH;
  for (int i = 0; i < n; ++i) {
    Link& out = dh.links[i];
    out.theta_offset = mdh.links[i].theta_offset;
    out.d = mdh.links[i].d;
    out.d_is_parameter = mdh.links[i].d_is_parameter;
    if (i + 1 < n) {
      out.a = mdh.links[i + 1].a;
      out.alpha = mdh.links[i + 1].alpha;
      out.beta = mdh.links[i + 1].beta;
      out.beta_is_parameter = mdh.links[i + 1].beta_is_parameter;
    } else {
      out.a = mdh.flange_a;
      out.alpha = mdh.flange_alpha;
      out.beta = 0.0;
      out.beta_is_parameter = false;
    }
    // A standard-DH link identifies exactly one of d and beta.
    if (!out.d_is_parameter && !out.beta_is_parameter) out.d_is_parameter = true;
    if (out.d_is_parameter && out.beta_is_parameter) out.d_is_parameter = false;
  }
  dh.flange_a = 0.0;
  dh.flange_alpha = 0.0;
  const Link& first = mdh.links[0];
  if (first.a != 0.0 || first.alpha != 0.0 || first.beta != 0.0) {
    Frame<double> first_normal;
    first_normal.TranslateLocal(Axis::kX, first.a);
    first_normal.RotateLocal(Axis::kX, MakeCosSin(first.alpha));
    first_normal.RotateLocal(Axis::kY, MakeCosSin(first.beta));
    dh.base = ParametersOf(FrameOf(mdh.base) * first_normal);
  }
  return dh;
}

RobotModel ToHayati(const RobotModel& dh, int joint) {
  Require(dh.convention == Convention::kStandardDH, "ToHayati: robot '" + dh.name + "' is not standard DH");
  const int n = dh.num_joints();
  const std::string which = "ToHayati: joint " + std::to_string(joint) + " of '" + dh.name + "'";
  Require(joint >= 1 && joint < n, which + ": needs a next joint whose offset d can take this joint's d");
  const Link& link = dh.links[joint - 1];
  Require(link.alpha == 0.0 && link.beta == 0.0,
          which + ": axes " + std::to_string(joint) + " and " + std::to_string(joint + 1) +
              " are not exactly parallel (alpha and beta must be 0)");
  RobotModel out = dh;
  out.links[joint].d += link.d;
  out.links[joint - 1].d = 0.0;
  out.links[joint - 1].d_is_parameter = false;
  out.links[joint - 1].beta_is_parameter = true;
  return out;
}

RobotModel FromHayati(const RobotModel& dh, int joint) {
  Require(dh.convention == Convention::kStandardDH, "FromHayati: robot '" + dh.name + "' is not standard DH");
  const std::string which = "FromHayati: joint " + std::to_string(joint) + " of '" + dh.name + "'";
  Require(joint >= 1 && joint <= dh.num_joints(), which + ": no such joint");
  Require(dh.links[joint - 1].beta == 0.0, which + ": beta is not zero, so it has no DH form");
  RobotModel out = dh;
  out.links[joint - 1].d_is_parameter = true;
  out.links[joint - 1].beta_is_parameter = false;
  return out;
}

}  // namespace rmc
