// Forward kinematics of a serial chain: the one routine, templated on the scalar, that every other part of rmc
// (Jacobians, inverse kinematics, measurement models, the Ceres residuals) evaluates.
//
// Two steps:
//   PrepareChain<T>(layout, geometry) takes the cosines and sines of the constant angles of the geometry once;
//   ChainPose(chain, q, recorder) walks the elementary motions of the chain from the base outwards.
// With T = double the chain is prepared once per robot and only the joint angles' trigonometry is paid per call;
// with T = ceres::Jet the chain is prepared from the Jet geometry, so derivatives flow through every value.
//
// The recorder sees every elementary motion with the frame it starts from: the closed-form Jacobians are built
// from those axes and points, so the Jacobians and the kinematics cannot disagree about the convention.
#pragma once

#include <array>
#include <type_traits>
#include <vector>

#include "rmc/core/frame.h"
#include "rmc/core/joint_trigonometry.h"
#include "rmc/core/parameters.h"
#include "rmc/core/robot_model.h"

namespace rmc {

// What the chain looks like, independent of its values.
struct ChainLayout {
  Convention convention = Convention::kStandardDH;
  int num_joints = 0;
};

ChainLayout LayoutOf(const RobotModel& model);

template <typename T>
struct PreparedLink {
  T theta_offset;
  T d;
  T a;
  CosSin<T> alpha;
  CosSin<T> beta;
  bool has_beta;  // false: beta is exactly zero and nothing needs its derivative, so Ry is skipped
};

template <typename T>
struct PreparedTransform {
  T x, y, z;
  CosSin<T> roll, pitch, yaw;
  bool present;  // false: exactly the identity and nothing needs its derivative
};

template <typename T>
struct PreparedChain {
  ChainLayout layout;
  std::array<PreparedLink<T>, kMaxJoints> links;
  std::array<T, kMaxJoints> theta_offsets;  // the links' theta offsets side by side, for JointCosSin
  T flange_a;
  CosSin<T> flange_alpha;
  bool has_flange;
  PreparedTransform<T> base;
  PreparedTransform<T> tool;
};

// What a recorder is told: the elementary motion of geometry value `index` (or of joint `joint`'s angle, with
// index = its theta_offset) about / along `axis` of frame `before`. For a joint both calls come at once.
struct NoRecorder {
  static constexpr bool kRecords = false;
  template <typename T>
  void Rotation(int, Axis, const Frame<T>&) {}
  template <typename T>
  void Translation(int, Axis, const Frame<T>&) {}
};

// geometry: GeometrySize(layout.num_joints) values in the layout of parameters.h.
// keep_all: when false (double, no derivatives) exact zeros of beta, flange, base and tool are skipped; with
// true every elementary motion is applied so that recorders and Jets see all of them.
template <typename T>
PreparedChain<T> PrepareChain(const ChainLayout& layout, const T* geometry, bool keep_all) {
  PreparedChain<T> chain;
  chain.layout = layout;
  const int n = layout.num_joints;
  auto is_zero = [](const T& value) {
    if constexpr (std::is_same_v<T, double>) {
      return value == 0.0;
    } else {
      return false;
    }
  };
  for (int i = 0; i < n; ++i) {
    const T* link = geometry + kValuesPerLink * i;
    PreparedLink<T>& out = chain.links[i];
    out.theta_offset = link[static_cast<int>(LinkValue::kThetaOffset)];
    chain.theta_offsets[i] = out.theta_offset;
    out.d = link[static_cast<int>(LinkValue::kD)];
    out.a = link[static_cast<int>(LinkValue::kA)];
    out.alpha = MakeCosSin(link[static_cast<int>(LinkValue::kAlpha)]);
    const T& beta = link[static_cast<int>(LinkValue::kBeta)];
    out.has_beta = keep_all || !is_zero(beta);
    out.beta = MakeCosSin(beta);
  }
  chain.flange_a = geometry[FlangeAIndex(n)];
  chain.flange_alpha = MakeCosSin(geometry[FlangeAlphaIndex(n)]);
  chain.has_flange = layout.convention == Convention::kModifiedDH &&
                     (keep_all || !is_zero(geometry[FlangeAIndex(n)]) || !is_zero(geometry[FlangeAlphaIndex(n)]));
  auto prepare_transform = [&](const T* v) {
    PreparedTransform<T> t;
    t.x = v[0];
    t.y = v[1];
    t.z = v[2];
    t.roll = MakeCosSin(v[3]);
    t.pitch = MakeCosSin(v[4]);
    t.yaw = MakeCosSin(v[5]);
    t.present = keep_all;
    for (int k = 0; k < 6; ++k) t.present = t.present || !is_zero(v[k]);
    return t;
  };
  chain.base = prepare_transform(geometry + BaseIndex(n, 0));
  chain.tool = prepare_transform(geometry + ToolIndex(n, 0));
  return chain;
}

namespace internal {

// Trans(x, y, z) * Rz(yaw) * Ry(pitch) * Rx(roll), applied to `frame`; first_index is the geometry index of x.
template <typename T, typename Recorder>
void ApplyTransform(const PreparedTransform<T>& t, int first_index, Frame<T>* frame, Recorder& recorder) {
  if (!t.present) return;
  const T* translation[3] = {&t.x, &t.y, &t.z};
  for (int k = 0; k < 3; ++k) {
    if constexpr (Recorder::kRecords) recorder.Translation(first_index + k, static_cast<Axis>(k), *frame);
    frame->TranslateLocal(static_cast<Axis>(k), *translation[k]);
  }
  if constexpr (Recorder::kRecords) recorder.Rotation(first_index + 5, Axis::kZ, *frame);
  frame->RotateLocal(Axis::kZ, t.yaw);
  if constexpr (Recorder::kRecords) recorder.Rotation(first_index + 4, Axis::kY, *frame);
  frame->RotateLocal(Axis::kY, t.pitch);
  if constexpr (Recorder::kRecords) recorder.Rotation(first_index + 3, Axis::kX, *frame);
  frame->RotateLocal(Axis::kX, t.roll);
}

}  // namespace internal

// Pose of the flange in the world (base transform included, tool not). joint_frames, if given, receives the
// frame of every link after its transform (n frames: for standard DH frame i sits on axis i+1, for modified DH
// on axis i), for plots of the joint origins.
template <typename T, typename Recorder = NoRecorder>
Frame<T> FlangePose(const PreparedChain<T>& chain, const T* q, Recorder& recorder, Frame<T>* joint_frames = nullptr) {
  const int n = chain.layout.num_joints;
  Frame<T> frame;
  internal::ApplyTransform(chain.base, BaseIndex(n, 0), &frame, recorder);
  const bool standard = chain.layout.convention == Convention::kStandardDH;
  std::array<CosSin<T>, kMaxJoints> joint_trig;
  JointCosSin(q, chain.theta_offsets.data(), n, joint_trig.data());
  for (int i = 0; i < n; ++i) {
    const PreparedLink<T>& link = chain.links[i];
    const int base_index = kValuesPerLink * i;
    auto joint_rotation = [&]() {
      if constexpr (Recorder::kRecords)
        recorder.Rotation(base_index + static_cast<int>(LinkValue::kThetaOffset), Axis::kZ, frame);
      frame.RotateLocal(Axis::kZ, joint_trig[i]);
      if constexpr (Recorder::kRecords) recorder.Translation(base_index + static_cast<int>(LinkValue::kD), Axis::kZ, frame);
      frame.TranslateLocal(Axis::kZ, link.d);
    };
    auto common_normal = [&]() {
      if constexpr (Recorder::kRecords) recorder.Translation(base_index + static_cast<int>(LinkValue::kA), Axis::kX, frame);
      frame.TranslateLocal(Axis::kX, link.a);
      if constexpr (Recorder::kRecords) recorder.Rotation(base_index + static_cast<int>(LinkValue::kAlpha), Axis::kX, frame);
      frame.RotateLocal(Axis::kX, link.alpha);
      if (link.has_beta) {
        if constexpr (Recorder::kRecords) recorder.Rotation(base_index + static_cast<int>(LinkValue::kBeta), Axis::kY, frame);
        frame.RotateLocal(Axis::kY, link.beta);
      }
    };
    // Tx(a) and Rx(alpha) commute, so "Rx(alpha) Tx(a)" of modified DH is applied as Tx(a) Rx(alpha): one code path.
    if (standard) {
      joint_rotation();
      common_normal();
    } else {
      common_normal();
      joint_rotation();
    }
    if (joint_frames != nullptr) joint_frames[i] = frame;
  }
  if (chain.has_flange) {
    if constexpr (Recorder::kRecords) recorder.Translation(FlangeAIndex(n), Axis::kX, frame);
    frame.TranslateLocal(Axis::kX, chain.flange_a);
    if constexpr (Recorder::kRecords) recorder.Rotation(FlangeAlphaIndex(n), Axis::kX, frame);
    frame.RotateLocal(Axis::kX, chain.flange_alpha);
  }
  return frame;
}

// Pose of the tool in the world: the flange pose followed by the tool transform.
template <typename T, typename Recorder = NoRecorder>
Frame<T> ToolPose(const PreparedChain<T>& chain, const T* q, Recorder& recorder, Frame<T>* joint_frames = nullptr) {
  Frame<T> frame = FlangePose(chain, q, recorder, joint_frames);
  internal::ApplyTransform(chain.tool, ToolIndex(chain.layout.num_joints, 0), &frame, recorder);
  return frame;
}

template <typename T>
Frame<T> FlangePose(const PreparedChain<T>& chain, const T* q) {
  NoRecorder none;
  return FlangePose(chain, q, none);
}

template <typename T>
Frame<T> ToolPose(const PreparedChain<T>& chain, const T* q) {
  NoRecorder none;
  return ToolPose(chain, q, none);
}

// Forward kinematics of one robot in double precision, prepared once. Cheap to copy; holds no reference to the
// model it was made from.
class Kinematics {
 public:
  explicit Kinematics(const RobotModel& model);

  int num_joints() const { return chain_.layout.num_joints; }
  const PreparedChain<double>& chain() const { return chain_; }

  // q has num_joints() angles in rad.
  Frame<double> Flange(const double* q) const { return FlangePose(chain_, q); }
  Frame<double> Tool(const double* q) const { return ToolPose(chain_, q); }
  // Origins (and axes) of all link frames, base first: num_joints() + 2 frames (base, links..., tool).
  std::vector<Frame<double>> AllFrames(const double* q) const;

 private:
  PreparedChain<double> chain_;
};

}  // namespace rmc
