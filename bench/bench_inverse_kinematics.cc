// Inverse kinematics, one core: all solutions of Pieper's method on the nominal robots (each checked by forward
// kinematics), the closed form alone, the check alone, and the refined solution on a perturbed (identified-like)
// KR 15/2.
#include <random>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "../core/src/lane_kinematics.h"
#include "../core/src/pieper.h"
#include "rmc/core/convention_conversion.h"
#include "rmc/core/forward_kinematics.h"
#include "rmc/core/inverse_kinematics.h"
#include "rmc/core/parameters.h"
#include "rmc/core/robot_file.h"

namespace rmc {
namespace {

RobotModel Robot(const std::string& name) {
  return LoadRobotFile(std::string(RMC_SOURCE_DIR) + "/config/robots/" + name + ".yaml");
}

// The KR 15/2 with alpha1 = -80 deg and alpha2 = 10 deg: still a spherical wrist (solved directly, no refinement),
// but neither perpendicular axes 1, 2 nor parallel axes 2, 3, so theta3 comes from the quartic itself (Ferrari)
// rather than from the quadratic factors that the nominal KR 15/2's quartic has.
RobotModel GeneralArm() {
  RobotModel model = Robot("kuka_kr15_2");
  constexpr double kDegree = 3.14159265358979323846 / 180.0;
  model.links[0].alpha = -80.0 * kDegree;
  model.links[1].alpha = 10.0 * kDegree;
  return model;
}

// The KR 15/2 with every geometry value (base and tool included) moved by up to 1e-4 (m or rad), which makes the
// wrist non-spherical (a4, a5, d5), and Hayati betas of up to 1e-4 rad on joints 1 to 5.
RobotModel PerturbedKuka() {
  RobotModel model = Robot("kuka_kr15_2");
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> delta(-1e-4, 1e-4);
  std::vector<double> g = PackGeometry(model);
  const int n = model.num_joints();
  for (int k = 0; k < GeometrySize(n); ++k) {
    if (k == FlangeAIndex(n) || k == FlangeAlphaIndex(n)) continue;  // a standard-DH chain has no flange pair
    if (k < kValuesPerLink * n && k % kValuesPerLink == static_cast<int>(LinkValue::kBeta)) continue;
    g[k] += delta(rng);
  }
  UnpackGeometry(g, &model);
  for (int i = 0; i < 5; ++i) model.links[i].beta = delta(rng);
  return model;
}

// A ring of random reachable targets (and seeds 1e-3 rad from the configurations they came from), so the branch
// predictor and the caches see varied inputs.
struct Targets {
  std::vector<Frame<double>> poses;
  std::vector<JointVector> seeds;
};

constexpr int kRing = 1024;

Targets MakeTargets(const RobotModel& model) {
  const Kinematics fk(model);
  std::mt19937 rng(1);
  Targets targets;
  for (int k = 0; k < kRing; ++k) {
    JointVector q;
    for (int i = 0; i < 6; ++i) {
      std::uniform_real_distribution<double> angle(model.joint_limits[i].lower, model.joint_limits[i].upper);
      q[i] = angle(rng);
    }
    targets.poses.push_back(fk.Tool(q.data()));
    for (double& angle : q) angle += 1e-3;
    targets.seeds.push_back(q);
  }
  return targets;
}

// Where the processor has AVX2 (core/src/ik_candidates.h), the closed-form stage runs in that build; the
// "/baseline" variants keep the baseline x86-64 build, which every x86-64 processor runs.
void BM_PieperAllSolutions(benchmark::State& state, const std::string& name, bool use_avx2) {
  const RobotModel model = name == "general_quartic" ? GeneralArm() : Robot(name);
  IkOptions options;
  options.use_avx2 = use_avx2;
  const InverseKinematics ik(model, options);
  const Targets targets = MakeTargets(model);
  size_t k = 0;
  size_t solutions = 0;
  for (auto _ : state) {
    const IkResult result = ik.SolveAll(targets.poses[k++ & (kRing - 1)]);
    solutions += result.solutions.size();
    benchmark::DoNotOptimize(result);
  }
  state.counters["solutions"] = static_cast<double>(solutions) / static_cast<double>(state.iterations());
}
BENCHMARK_CAPTURE(BM_PieperAllSolutions, crs_a465, std::string("crs_a465"), true);
BENCHMARK_CAPTURE(BM_PieperAllSolutions, kuka_kr15_2, std::string("kuka_kr15_2"), true);
BENCHMARK_CAPTURE(BM_PieperAllSolutions, puma560, std::string("puma560"), true);
BENCHMARK_CAPTURE(BM_PieperAllSolutions, general_quartic, std::string("general_quartic"), true);
BENCHMARK_CAPTURE(BM_PieperAllSolutions, crs_a465/baseline, std::string("crs_a465"), false);
BENCHMARK_CAPTURE(BM_PieperAllSolutions, kuka_kr15_2/baseline, std::string("kuka_kr15_2"), false);
BENCHMARK_CAPTURE(BM_PieperAllSolutions, puma560/baseline, std::string("puma560"), false);

// The closed form alone (core/src/pieper.h), without the forward-kinematics check of each candidate that
// SolveAll adds: the difference between the two is what checking every solution costs. This is the baseline build
// (the AVX2 build's SolvePieper is private to it).
void BM_PieperClosedFormOnly(benchmark::State& state, const std::string& name) {
  const RobotModel model = ToModifiedDH(name == "general_quartic" ? GeneralArm() : Robot(name));
  const internal::PieperGeometry geometry = internal::MakePieperGeometry(model);
  const Targets targets = MakeTargets(model);
  // The nominal robots have no base or tool transform and no alpha_0, a_0: frame 6 = tool * (Tx(a6) Rx(alpha6))^-1.
  Frame<double> X_6_tool;
  X_6_tool.TranslateLocal(Axis::kX, model.flange_a);
  X_6_tool.RotateLocal(Axis::kX, MakeCosSin(model.flange_alpha));
  std::vector<Frame<double>> frames6;
  for (const Frame<double>& pose : targets.poses) frames6.push_back(pose * X_6_tool.Inverse());
  std::array<double, 6> free_theta{};
  internal::PieperArms solutions;
  size_t k = 0;
  for (auto _ : state) {
    internal::SolvePieper(geometry, frames6[k++ & (kRing - 1)], free_theta, 1e-9, 0.0, &solutions);
    benchmark::DoNotOptimize(solutions);
  }
}
BENCHMARK_CAPTURE(BM_PieperClosedFormOnly, crs_a465, std::string("crs_a465"));
BENCHMARK_CAPTURE(BM_PieperClosedFormOnly, kuka_kr15_2, std::string("kuka_kr15_2"));
BENCHMARK_CAPTURE(BM_PieperClosedFormOnly, puma560, std::string("puma560"));
BENCHMARK_CAPTURE(BM_PieperClosedFormOnly, general_quartic, std::string("general_quartic"));

// One forward kinematics (Kinematics::Tool), what the check of one candidate cost before the check took four.
void BM_ForwardKinematicsCheck(benchmark::State& state, const std::string& name) {
  const RobotModel model = ToModifiedDH(Robot(name));
  const Kinematics fk(model);
  const Targets targets = MakeTargets(model);
  size_t k = 0;
  for (auto _ : state) benchmark::DoNotOptimize(fk.Tool(targets.seeds[k++ & (kRing - 1)].data()));
}
BENCHMARK_CAPTURE(BM_ForwardKinematicsCheck, kuka_kr15_2, std::string("kuka_kr15_2"));

// The forward kinematics of the check as SolveAll runs it: four candidates at once (core/src/lane_kinematics.h).
// SolveAll evaluates one such batch per solve on a perpendicular wrist (the mirrored wrists are bounded, not
// evaluated), two otherwise, then compares each pose with the target.
void BM_LaneCheckOfFourCandidates(benchmark::State& state, const std::string& name) {
  const RobotModel model = ToModifiedDH(Robot(name));
  const Kinematics fk(model);
  const internal::LaneChain lanes = internal::MakeLaneChain(fk.chain(), Vec3<double>(0.0, 0.0, 0.0));
  const Targets targets = MakeTargets(model);
  size_t k = 0;
  internal::LanePose pose;
  for (auto _ : state) {
    internal::Lanes q[6];
    for (int i = 0; i < 6; ++i) {
      const size_t first = (k & (kRing - 1)) & ~size_t{3};
      q[i] = internal::Lanes(targets.seeds[first][i], targets.seeds[first + 1][i], targets.seeds[first + 2][i],
                             targets.seeds[first + 3][i]);
    }
    k += 4;
    internal::LanePoses(lanes, q, &pose);
    benchmark::DoNotOptimize(pose);
  }
}
BENCHMARK_CAPTURE(BM_LaneCheckOfFourCandidates, kuka_kr15_2, std::string("kuka_kr15_2"));

// Nearest solution on the perturbed KR 15/2, refined to 1e-12 m and 1e-12 rad: max_nearest_solutions = 1 refines
// candidates nearest the seed first and stops at the first that converges within limits (what a path needs).
void BM_RefinedNearest(benchmark::State& state) {
  const RobotModel model = PerturbedKuka();
  IkOptions options;
  options.max_nearest_solutions = 1;
  const InverseKinematics ik(model, options);
  const Targets targets = MakeTargets(model);
  size_t k = 0;
  for (auto _ : state) {
    const size_t i = k++ & (kRing - 1);
    benchmark::DoNotOptimize(ik.SolveNearest(targets.poses[i], targets.seeds[i]));
  }
}
BENCHMARK(BM_RefinedNearest);

// The same with the default options: every candidate refined, all solutions returned sorted by distance.
void BM_RefinedNearestAllSolutions(benchmark::State& state) {
  const RobotModel model = PerturbedKuka();
  const InverseKinematics ik(model);
  const Targets targets = MakeTargets(model);
  size_t k = 0;
  for (auto _ : state) {
    const size_t i = k++ & (kRing - 1);
    benchmark::DoNotOptimize(ik.SolveNearest(targets.poses[i], targets.seeds[i]));
  }
}
BENCHMARK(BM_RefinedNearestAllSolutions);

// Nearest solution on the nominal KR 15/2 with max_nearest_solutions = 1 (closed form, one or two checks).
void BM_NominalNearest(benchmark::State& state) {
  const RobotModel model = Robot("kuka_kr15_2");
  IkOptions options;
  options.max_nearest_solutions = 1;
  const InverseKinematics ik(model, options);
  const Targets targets = MakeTargets(model);
  size_t k = 0;
  for (auto _ : state) {
    const size_t i = k++ & (kRing - 1);
    benchmark::DoNotOptimize(ik.SolveNearest(targets.poses[i], targets.seeds[i]));
  }
}
BENCHMARK(BM_NominalNearest);

}  // namespace
}  // namespace rmc
