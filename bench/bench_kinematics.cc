// Forward kinematics and Jacobians, one core. Results and the command that produced them: docs/performance.md.
#include <random>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "rmc/core/forward_kinematics.h"
#include "rmc/core/jacobian.h"
#include "rmc/core/parameters.h"
#include "rmc/core/robot_file.h"

namespace rmc {
namespace {

RobotModel Robot(const std::string& name) {
  return LoadRobotFile(std::string(RMC_SOURCE_DIR) + "/config/robots/" + name + ".yaml");
}

// A ring of random configurations, so the branch predictor and the caches see varied inputs.
std::vector<std::vector<double>> Configurations(const RobotModel& model, int count) {
  std::mt19937 rng(1);
  std::vector<std::vector<double>> qs(count, std::vector<double>(model.num_joints()));
  for (auto& q : qs) {
    for (int i = 0; i < model.num_joints(); ++i) {
      std::uniform_real_distribution<double> angle(model.joint_limits[i].lower, model.joint_limits[i].upper);
      q[i] = angle(rng);
    }
  }
  return qs;
}

constexpr int kRing = 1024;

void BM_ForwardKinematicsTool(benchmark::State& state, const std::string& name) {
  const RobotModel model = Robot(name);
  const Kinematics fk(model);
  const auto qs = Configurations(model, kRing);
  size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(fk.Tool(qs[k++ & (kRing - 1)].data()));
  }
}
BENCHMARK_CAPTURE(BM_ForwardKinematicsTool, crs_a465, std::string("crs_a465"));
BENCHMARK_CAPTURE(BM_ForwardKinematicsTool, kuka_kr15_2, std::string("kuka_kr15_2"));

void BM_GeometricJacobian(benchmark::State& state) {
  const RobotModel model = Robot("kuka_kr15_2");
  const Kinematics fk(model);
  const auto qs = Configurations(model, kRing);
  size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(GeometricJacobian(fk, qs[k++ & (kRing - 1)].data()));
  }
}
BENCHMARK(BM_GeometricJacobian);

// The paper's 3 x 24 position Jacobian (state.range(0) = 3) and the 6 x 24 full-pose one (6), 24 DH values.
void BM_IdentificationJacobianClosedForm(benchmark::State& state) {
  const RobotModel model = Robot("kuka_kr15_2");
  const IdentificationJacobian jacobian(model, ModelParameterIndices(model));
  const MeasuredQuantity quantity = state.range(0) == 3 ? MeasuredQuantity::kPosition : MeasuredQuantity::kPose;
  const auto qs = Configurations(model, kRing);
  Eigen::MatrixXd J(RowsOf(quantity), jacobian.num_columns());
  size_t k = 0;
  for (auto _ : state) {
    jacobian.Compute(qs[k++ & (kRing - 1)].data(), quantity, &J);
    benchmark::DoNotOptimize(J.data());
  }
  state.SetLabel(std::to_string(J.rows()) + " x " + std::to_string(J.cols()));
}
BENCHMARK(BM_IdentificationJacobianClosedForm)->Arg(3)->Arg(6);

void BM_IdentificationJacobianAutoDiff(benchmark::State& state) {
  const RobotModel model = Robot("kuka_kr15_2");
  const std::vector<int> indices = ModelParameterIndices(model);
  const MeasuredQuantity quantity = state.range(0) == 3 ? MeasuredQuantity::kPosition : MeasuredQuantity::kPose;
  const auto qs = Configurations(model, kRing);
  size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(IdentificationJacobianAutoDiff(model, qs[k++ & (kRing - 1)].data(), indices, quantity));
  }
}
BENCHMARK(BM_IdentificationJacobianAutoDiff)->Arg(3)->Arg(6);

}  // namespace
}  // namespace rmc
