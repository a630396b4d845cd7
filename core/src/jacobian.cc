#include "rmc/core/jacobian.h"

#include <array>
#include <stdexcept>
#include <string>

#include <ceres/jet.h>

#include "rmc/core/parameters.h"

namespace rmc {

namespace {

// One elementary motion as the closed form needs it: a world axis and, for a rotation, a point on it.
struct ElementaryMotion {
  bool recorded = false;
  bool rotation = false;
  Vec3<double> axis;
  Vec3<double> point;
};

struct MotionRecorder {
  static constexpr bool kRecords = true;
  std::array<ElementaryMotion, kMaxGeometrySize> motions;

  void Rotation(int index, Axis axis, const Frame<double>& before) {
    motions[index] = {true, true, before.R.col(static_cast<int>(axis)), before.p};
  }
  void Translation(int index, Axis axis, const Frame<double>& before) {
    motions[index] = {true, false, before.R.col(static_cast<int>(axis)), before.p};
  }
};

// Column of one elementary motion for the tool origin p: [u x (p - o); u] or [u; 0].
void WriteColumn(const ElementaryMotion& motion, const Vec3<double>& p, int rows, double* column) {
  if (!motion.recorded) {
    // A value the chain does not use (for example flange_a of a standard-DH chain) moves nothing.
    for (int r = 0; r < rows; ++r) column[r] = 0.0;
    return;
  }
  Vec3<double> linear;
  Vec3<double> angular;
  if (motion.rotation) {
    linear = motion.axis.cross(p - motion.point);
    angular = motion.axis;
  } else {
    linear = motion.axis;
    angular.setZero();
  }
  for (int r = 0; r < 3; ++r) column[r] = linear[r];
  if (rows == 6) {
    for (int r = 0; r < 3; ++r) column[3 + r] = angular[r];
  }
}

void CheckIndices(const std::vector<int>& indices, int geometry_size) {
  for (int index : indices) {
    if (index < 0 || index >= geometry_size) {
      throw std::invalid_argument("identification Jacobian: geometry index " + std::to_string(index) +
                                  " outside 0.." + std::to_string(geometry_size - 1));
    }
  }
}

}  // namespace

Eigen::MatrixXd GeometricJacobian(const Kinematics& kinematics, const double* q) {
  MotionRecorder recorder;
  const int n = kinematics.num_joints();
  const Frame<double> tool = ToolPose(kinematics.chain(), q, recorder);
  Eigen::MatrixXd jacobian(6, n);
  for (int i = 0; i < n; ++i) {
    // The joint angle enters exactly where its theta offset does.
    WriteColumn(recorder.motions[LinkValueIndex(i, LinkValue::kThetaOffset)], tool.p, 6, jacobian.col(i).data());
  }
  return jacobian;
}

IdentificationJacobian::IdentificationJacobian(const RobotModel& model, std::vector<int> indices)
    : indices_(std::move(indices)) {
  const std::vector<double> geometry = PackGeometry(model);
  CheckIndices(indices_, static_cast<int>(geometry.size()));
  // keep_all: every elementary motion is walked, also those whose value is zero, since their columns are not.
  chain_ = PrepareChain<double>(LayoutOf(model), geometry.data(), /*keep_all=*/true);
}

void IdentificationJacobian::Compute(const double* q, MeasuredQuantity quantity, Eigen::MatrixXd* jacobian) const {
  const int rows = RowsOf(quantity);
  jacobian->resize(rows, num_columns());
  MotionRecorder recorder;
  const Frame<double> tool = ToolPose(chain_, q, recorder);
  for (int c = 0; c < num_columns(); ++c) {
    WriteColumn(recorder.motions[indices_[c]], tool.p, rows, jacobian->col(c).data());
  }
}

Eigen::MatrixXd IdentificationJacobianAutoDiff(const RobotModel& model, const double* q,
                                               const std::vector<int>& indices, MeasuredQuantity quantity) {
  // Jets of a fixed width; the columns are filled a chunk at a time.
  constexpr int kChunk = 4;
  using Jet = ceres::Jet<double, kChunk>;
  const std::vector<double> geometry = PackGeometry(model);
  CheckIndices(indices, static_cast<int>(geometry.size()));
  const int n = model.num_joints();
  const int rows = RowsOf(quantity);
  Eigen::MatrixXd jacobian(rows, static_cast<int>(indices.size()));
  std::vector<Jet> q_jet(n);
  for (int i = 0; i < n; ++i) q_jet[i] = Jet(q[i]);
  for (int first = 0; first < static_cast<int>(indices.size()); first += kChunk) {
    std::vector<Jet> g(geometry.size());
    for (size_t k = 0; k < geometry.size(); ++k) g[k] = Jet(geometry[k]);
    const int count = std::min<int>(kChunk, static_cast<int>(indices.size()) - first);
    for (int k = 0; k < count; ++k) g[indices[first + k]].v[k] += 1.0;
    const PreparedChain<Jet> chain = PrepareChain<Jet>(LayoutOf(model), g.data(), /*keep_all=*/true);
    const Frame<Jet> tool = ToolPose(chain, q_jet.data());
    Mat3<double> R0;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) R0(r, c) = tool.R(r, c).a;
    for (int k = 0; k < count; ++k) {
      const int column = first + k;
      for (int r = 0; r < 3; ++r) jacobian(r, column) = tool.p[r].v[k];
      if (rows == 6) {
        // dR R0^T is the skew matrix of the small rotation; take its antisymmetric part.
        Mat3<double> dR;
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) dR(r, c) = tool.R(r, c).v[k];
        const Mat3<double> omega = dR * R0.transpose();
        jacobian(3, column) = 0.5 * (omega(2, 1) - omega(1, 2));
        jacobian(4, column) = 0.5 * (omega(0, 2) - omega(2, 0));
        jacobian(5, column) = 0.5 * (omega(1, 0) - omega(0, 1));
      }
    }
  }
  return jacobian;
}

}  // namespace rmc
