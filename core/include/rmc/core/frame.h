// Rigid frames and the elementary motions that kinematic chains are made of.
//
// A Frame<T> X_AB is the pose of frame B in frame A: rotation R (columns are B's axes in A) and origin p of B in A.
// Everything is templated on the scalar so that the same code serves double and ceres::Jet (automatic
// differentiation). Elementary motions are applied by post-multiplication, X_AC = X_AB * E_BC, because a kinematic
// chain is read from the base outwards; each one touches only the columns it changes.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <type_traits>

namespace rmc {

template <typename T>
using Vec3 = Eigen::Matrix<T, 3, 1>;
template <typename T>
using Mat3 = Eigen::Matrix<T, 3, 3>;

// Cosine and sine of one angle, computed once and reused.
template <typename T>
struct CosSin {
  T c;
  T s;
};

template <typename T>
CosSin<T> MakeCosSin(const T& angle) {
  using std::cos;
  using std::sin;
  return {cos(angle), sin(angle)};
}

// The three axes of a frame, as indices into its rotation's columns.
enum class Axis { kX = 0, kY = 1, kZ = 2 };

template <typename T>
struct Frame {
  Mat3<T> R = Mat3<T>::Identity();
  Vec3<T> p = Vec3<T>::Zero();

  static Frame Identity() { return Frame(); }

  // X_AC = X_AB * X_BC.
  Frame operator*(const Frame& X_BC) const {
    Frame X_AC;
    X_AC.R = R * X_BC.R;
    X_AC.p = R * X_BC.p + p;
    return X_AC;
  }

  Vec3<T> operator*(const Vec3<T>& p_B) const { return R * p_B + p; }

  // X_BA from X_AB.
  Frame Inverse() const {
    Frame X_BA;
    X_BA.R = R.transpose();
    X_BA.p = -(X_BA.R * p);
    return X_BA;
  }

  // Post-multiply by a rotation about this frame's own axis (the frame's origin does not move).
  void RotateLocal(Axis axis, const CosSin<T>& cs) {
    // Columns i and j of R are the two axes that turn; for a rotation about k they are (k+1, k+2) mod 3. Written
    // element by element: with ceres::Jet, Eigen column expressions would build temporaries of every Jet.
    const int k = static_cast<int>(axis);
    const int i = (k + 1) % 3;
    const int j = (k + 2) % 3;
    if constexpr (std::is_same_v<T, double>) {
      const Vec3<T> ci = R.col(i);
      const Vec3<T> cj = R.col(j);
      R.col(i) = ci * cs.c + cj * cs.s;
      R.col(j) = cj * cs.c - ci * cs.s;
    } else {
      for (int r = 0; r < 3; ++r) {
        const T a = R(r, i);
        const T b = R(r, j);
        R(r, i) = a * cs.c + b * cs.s;
        R(r, j) = b * cs.c - a * cs.s;
      }
    }
  }

  // Post-multiply by a translation along this frame's own axis.
  void TranslateLocal(Axis axis, const T& distance) {
    const int k = static_cast<int>(axis);
    if constexpr (std::is_same_v<T, double>) {
      p += R.col(k) * distance;
    } else {
      for (int r = 0; r < 3; ++r) p[r] += R(r, k) * distance;
    }
  }
};

// Rotation matrix of an elementary rotation about a principal axis.
template <typename T>
Mat3<T> ElementaryRotation(Axis axis, const T& angle) {
  Frame<T> frame;
  frame.RotateLocal(axis, MakeCosSin(angle));
  return frame.R;
}

// Converts a Frame<double> to Frame<T> (for example to a constant ceres::Jet).
template <typename T>
Frame<T> CastFrame(const Frame<double>& frame) {
  Frame<T> out;
  out.R = frame.R.template cast<T>();
  out.p = frame.p.template cast<T>();
  return out;
}

}  // namespace rmc
