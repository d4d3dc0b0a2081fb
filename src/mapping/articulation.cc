// SPDX-License-Identifier: BSD-3-Clause
//
// Articulation learning: sample consensus over rigid, prismatic and revolute
// hypotheses, Levenberg-Marquardt (Eigen's unsupported module) on the
// revolute model's inliers, and the choice of the lowest BIC.
#include "somkb/mapping/articulation.h"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <sstream>
#include <unsupported/Eigen/NonLinearOptimization>
#include <unsupported/Eigen/NumericalDiff>

#include "nlohmann/json.hpp"

namespace somkb::mapping {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

constexpr double kPi = 3.14159265358979323846;

// The samples, time-sorted, in the form the fitting works on.
struct Data {
  std::vector<Vector3d> p;
  std::vector<Matrix3d> R;     // empty when no orientations were given
  std::vector<Vector3d> turn;  // rotation vector of R[i] R[0]^T (angle times axis), with R
  bool has_rotation() const { return !R.empty(); }
  std::size_t size() const { return p.size(); }
};

// Per-sample residuals of a hypothesis and what they cost.
struct Score {
  double cost = 0.0;  // sum over samples of min(r^2/sigma^2, gate^2) per residual kind
  int inliers = 0;
  double sum_sq_inlier = 0.0;  // m^2, position residuals of inliers
  std::vector<bool> inlier;
};

class Scorer {
 public:
  Scorer(const Data& d, const ArticulationOptions& o) : d_(d), o_(o) {
    gate_sq_ = o.gate_sigmas * o.gate_sigmas;
  }
  // Adds one sample's position residual (m) and squared rotation residual
  // (rad^2).
  void Add(Score& s, std::size_t i, double r_m, double w_sq) const {
    double c = std::min(r_m * r_m / (o_.position_sigma_m * o_.position_sigma_m), gate_sq_);
    bool in = r_m <= o_.gate_sigmas * o_.position_sigma_m;
    if (d_.has_rotation()) {
      const double w_gate = o_.gate_sigmas * o_.orientation_sigma_rad;
      c += std::min(w_sq / (o_.orientation_sigma_rad * o_.orientation_sigma_rad), gate_sq_);
      in = in && w_sq <= w_gate * w_gate;
    }
    s.cost += c;
    if (in) {
      ++s.inliers;
      s.sum_sq_inlier += r_m * r_m;
    }
    s.inlier[i] = in;
  }
  // Log-likelihood of a total cost: the Gaussian's normaliser is the same for
  // every model, so it only shifts all BICs alike; it is kept so that the
  // figure is a true log density.
  double LogLikelihood(double cost) const {
    const double n = static_cast<double>(d_.size());
    double norm = 1.5 * std::log(2.0 * kPi * o_.position_sigma_m * o_.position_sigma_m);
    if (d_.has_rotation())
      norm += 1.5 * std::log(2.0 * kPi * o_.orientation_sigma_rad * o_.orientation_sigma_rad);
    return -0.5 * cost - n * norm;
  }

 private:
  const Data& d_;
  const ArticulationOptions& o_;
  double gate_sq_ = 0.0;
};

Score NewScore(std::size_t n) {
  Score s;
  s.inlier.assign(n, false);
  return s;
}

// The squared rotation angle of A^T B from its trace, without forming the
// product. Scoring needs only the square, and for the small angles that
// decide it (within the gate, a few degrees) the series of acos^2 in
// x = 2 (1 - cos) is exact to 1e-4 relative, where acos took a fifth of the
// learner's time.
double SquaredAngleBetween(const Matrix3d& a, const Matrix3d& b) {
  const double c = std::clamp(0.5 * ((a.array() * b.array()).sum() - 1.0), -1.0, 1.0);
  const double x = 2.0 * (1.0 - c);
  if (x < 0.5) return x * (1.0 + x * (1.0 / 12.0 + x / 90.0));
  const double w = std::acos(c);
  return w * w;
}

// The chordal L2 mean of rotations (projection of their sum onto SO(3)).
Matrix3d ChordalMean(const std::vector<Matrix3d>& rs) {
  Matrix3d m = Matrix3d::Zero();
  for (const Matrix3d& r : rs) m += r;
  Eigen::JacobiSVD<Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Matrix3d fix = Matrix3d::Identity();
  fix(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  return svd.matrixU() * fix * svd.matrixV().transpose();
}

// Two unit vectors completing n to a right-handed frame.
void Basis(const Vector3d& n, Vector3d* e1, Vector3d* e2) {
  const Vector3d helper = std::fabs(n.x()) < 0.9 ? Vector3d::UnitX() : Vector3d::UnitY();
  *e1 = n.cross(helper).normalized();
  *e2 = n.cross(*e1);
}

// ---- rigid: one point (and orientation) -------------------------------------

struct RigidModel {
  Vector3d c = Vector3d::Zero();
  Matrix3d R0 = Matrix3d::Identity();
};

Score ScoreRigid(const Data& d, const Scorer& sc, const RigidModel& m) {
  Score s = NewScore(d.size());
  for (std::size_t i = 0; i < d.size(); ++i)
    sc.Add(s, i, (d.p[i] - m.c).norm(), d.has_rotation() ? SquaredAngleBetween(m.R0, d.R[i]) : 0.0);
  return s;
}

RigidModel RefitRigid(const Data& d, const std::vector<bool>& in, const RigidModel& fallback) {
  Vector3d sum = Vector3d::Zero();
  std::vector<Matrix3d> rs;
  int k = 0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (!in[i]) continue;
    sum += d.p[i];
    if (d.has_rotation()) rs.push_back(d.R[i]);
    ++k;
  }
  if (k == 0) return fallback;
  RigidModel m;
  m.c = sum / k;
  m.R0 = d.has_rotation() ? ChordalMean(rs) : Matrix3d::Identity();
  return m;
}

// ---- prismatic: a line (and a constant orientation) -------------------------

struct PrismaticModel {
  Vector3d point = Vector3d::Zero();
  Vector3d dir = Vector3d::UnitX();
  Matrix3d R0 = Matrix3d::Identity();
};

double LineDistance(const PrismaticModel& m, const Vector3d& p) {
  const Vector3d v = p - m.point;
  return (v - v.dot(m.dir) * m.dir).norm();
}

Score ScorePrismatic(const Data& d, const Scorer& sc, const PrismaticModel& m) {
  Score s = NewScore(d.size());
  for (std::size_t i = 0; i < d.size(); ++i)
    sc.Add(s, i, LineDistance(m, d.p[i]),
           d.has_rotation() ? SquaredAngleBetween(m.R0, d.R[i]) : 0.0);
  return s;
}

// The least-squares line of the inliers (PCA), which is the exact minimiser
// of the perpendicular residuals, so no iterative solver is needed.
std::optional<PrismaticModel> RefitPrismatic(const Data& d, const std::vector<bool>& in) {
  Vector3d mean = Vector3d::Zero();
  std::vector<Matrix3d> rs;
  int k = 0;
  for (std::size_t i = 0; i < d.size(); ++i)
    if (in[i]) {
      mean += d.p[i];
      if (d.has_rotation()) rs.push_back(d.R[i]);
      ++k;
    }
  if (k < 2) return std::nullopt;
  mean /= k;
  Matrix3d cov = Matrix3d::Zero();
  for (std::size_t i = 0; i < d.size(); ++i)
    if (in[i]) cov += (d.p[i] - mean) * (d.p[i] - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Matrix3d> eig(cov);
  PrismaticModel m;
  m.point = mean;
  m.dir = eig.eigenvectors().col(2).normalized();
  m.R0 = d.has_rotation() ? ChordalMean(rs) : Matrix3d::Identity();
  return m;
}

// ---- revolute: a circle in a plane (and an orientation turning with it) ------

struct RevoluteModel {
  Vector3d c = Vector3d::Zero();   // centre
  Vector3d n = Vector3d::UnitZ();  // axis
  double r = 0.0;
  Matrix3d R0 = Matrix3d::Identity();  // orientation at angle 0 (direction e1 of Basis(n))
};

// Position residual and angle (about n, from e1) of p.
void CircleResidual(const RevoluteModel& m, const Vector3d& p, double* dist, double* theta) {
  const Vector3d v = p - m.c;
  const double axial = v.dot(m.n);
  const Vector3d radial = v - axial * m.n;
  const double rn = radial.norm();
  *dist = std::hypot(axial, rn - m.r);
  Vector3d e1, e2;
  Basis(m.n, &e1, &e2);
  *theta = std::atan2(radial.dot(e2), radial.dot(e1));
}

Matrix3d RotationAbout(const Vector3d& n, double angle) {
  return Eigen::AngleAxisd(angle, n).toRotationMatrix();
}

// The rotation about unit n by the angle whose cosine and sine are c and s
// (Rodrigues without the trigonometry: the scoring loops know c and s from
// a point's radial direction).
Matrix3d RotationCs(const Vector3d& n, double c, double s) {
  Matrix3d k;
  k << 0, -n.z(), n.y(), n.z(), 0, -n.x(), -n.y(), n.x(), 0;
  return c * Matrix3d::Identity() + s * k + (1.0 - c) * n * n.transpose();
}

// One point against a circle whose axis basis is known: the position
// residual and the cosine and sine of its angle from e1.
struct Radial {
  double dist = 0.0, c = 1.0, s = 0.0;
};
Radial RadialOf(const RevoluteModel& m, const Vector3d& e1, const Vector3d& e2, const Vector3d& p) {
  const Vector3d v = p - m.c;
  const double axial = v.dot(m.n);
  const Vector3d radial = v - axial * m.n;
  const double rn = radial.norm();
  Radial out;
  out.dist = std::sqrt(axial * axial + (rn - m.r) * (rn - m.r));
  if (rn > 1e-12) out.c = radial.dot(e1) / rn, out.s = radial.dot(e2) / rn;
  return out;
}

// The orientation at angle 0 that best explains the inliers' orientations
// (their chordal mean once each is turned back to angle 0).
Matrix3d RevoluteR0(const Data& d, const RevoluteModel& m, const std::vector<bool>& in) {
  Vector3d e1, e2;
  Basis(m.n, &e1, &e2);
  Matrix3d sum = Matrix3d::Zero();
  int k = 0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (!in[i]) continue;
    const Radial q = RadialOf(m, e1, e2, d.p[i]);
    sum.noalias() += RotationCs(m.n, q.c, -q.s) * d.R[i];
    ++k;
  }
  if (k == 0) return Matrix3d::Identity();
  Eigen::JacobiSVD<Matrix3d> svd(sum, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Matrix3d fix = Matrix3d::Identity();
  fix(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  return svd.matrixU() * fix * svd.matrixV().transpose();
}

Score ScoreRevolute(const Data& d, const Scorer& sc, const RevoluteModel& m) {
  Score s = NewScore(d.size());
  Vector3d e1, e2;
  Basis(m.n, &e1, &e2);
  for (std::size_t i = 0; i < d.size(); ++i) {
    const Radial q = RadialOf(m, e1, e2, d.p[i]);
    const double w =
        d.has_rotation() ? SquaredAngleBetween(RotationCs(m.n, q.c, q.s) * m.R0, d.R[i]) : 0.0;
    sc.Add(s, i, q.dist, w);
  }
  return s;
}

// The circle through three points; nullopt when they are (nearly) collinear.
std::optional<RevoluteModel> CircleThrough(const Vector3d& p1,
                                           const Vector3d& p2,
                                           const Vector3d& p3) {
  const Vector3d a = p1 - p3, b = p2 - p3;
  const Vector3d axb = a.cross(b);
  const double den = 2.0 * axb.squaredNorm();
  if (den < 1e-12) return std::nullopt;
  RevoluteModel m;
  m.c = p3 + (a.squaredNorm() * b - b.squaredNorm() * a).cross(axb) / den;
  m.n = axb.normalized();
  m.r = (p1 - m.c).norm();
  return m;
}

// The least-squares circle (Kasa) of the points projected on the plane
// through their mean perpendicular to n.
std::optional<RevoluteModel> CircleAbout(const Data& d,
                                         const std::vector<bool>& in,
                                         const Vector3d& n) {
  Vector3d e1, e2;
  Basis(n, &e1, &e2);
  Vector3d mean = Vector3d::Zero();
  int k = 0;
  for (std::size_t i = 0; i < d.size(); ++i)
    if (in[i]) mean += d.p[i], ++k;
  if (k < 3) return std::nullopt;
  mean /= k;
  // Normal equations of the 3-unknown linear fit (no allocation).
  Eigen::Matrix3d AtA = Eigen::Matrix3d::Zero();
  Eigen::Vector3d Atb = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (!in[i]) continue;
    const double x = (d.p[i] - mean).dot(e1), y = (d.p[i] - mean).dot(e2);
    const Eigen::Vector3d a(x, y, 1.0);
    AtA.noalias() += a * a.transpose();
    Atb += -(x * x + y * y) * a;
  }
  const Eigen::Vector3d s = AtA.ldlt().solve(Atb);
  if (!s.allFinite()) return std::nullopt;
  const double cx = -0.5 * s(0), cy = -0.5 * s(1);
  const double r2 = cx * cx + cy * cy - s(2);
  if (!(r2 > 0.0) || !std::isfinite(r2)) return std::nullopt;
  RevoluteModel m;
  m.c = mean + cx * e1 + cy * e2;
  m.n = n;
  m.r = std::sqrt(r2);
  return m;
}

// Geometric circle fit: centre (3), axis (2, a tangent step from n0) and
// radius; residuals are each inlier's axial and radial offsets. With
// orientations, also the orientation at angle 0 (3, a rotation vector applied
// to R0) and each inlier's rotation residual, scaled by sigma_p / sigma_r so
// that both kinds weigh as the likelihood weighs them.
struct CircleFunctor {
  using Scalar = double;
  using InputType = Eigen::VectorXd;
  using ValueType = Eigen::VectorXd;
  using JacobianType = Eigen::MatrixXd;
  enum { InputsAtCompileTime = Eigen::Dynamic, ValuesAtCompileTime = Eigen::Dynamic };

  const std::vector<Vector3d>* pts = nullptr;
  const std::vector<Matrix3d>* rots = nullptr;  // same length as pts, or null
  Vector3d n0, e1, e2;
  Matrix3d R0 = Matrix3d::Identity();
  double rot_weight = 1.0;  // sigma_p / sigma_r, metres per radian

  int inputs() const { return rots ? 9 : 6; }
  int values() const { return static_cast<int>((rots ? 5 : 2) * pts->size()); }
  Vector3d Axis(const Eigen::VectorXd& x) const {
    return (n0 + x(3) * e1 + x(4) * e2).normalized();
  }
  Matrix3d Start(const Eigen::VectorXd& x) const {
    const Vector3d w(x(6), x(7), x(8));
    const double a = w.norm();
    if (a < 1e-12) return R0;
    return Eigen::AngleAxisd(a, w / a).toRotationMatrix() * R0;
  }
  int operator()(const Eigen::VectorXd& x, Eigen::VectorXd& f) const {
    const Vector3d c(x(0), x(1), x(2));
    const Vector3d n = Axis(x);
    Vector3d b1, b2;
    Basis(n, &b1, &b2);
    const Matrix3d r0 = rots ? Start(x) : Matrix3d::Identity();
    const int stride = rots ? 5 : 2;
    for (std::size_t i = 0; i < pts->size(); ++i) {
      const Vector3d v = (*pts)[i] - c;
      const double axial = v.dot(n);
      const Vector3d radial = v - axial * n;
      const double rn = radial.norm();
      f(stride * i) = axial;
      f(stride * i + 1) = rn - x(5);
      if (!rots) continue;
      const double cs = rn > 1e-12 ? radial.dot(b1) / rn : 1.0;
      const double sn = rn > 1e-12 ? radial.dot(b2) / rn : 0.0;
      // The residual rotation's log (angle times axis) from its skew part.
      const Matrix3d e = (RotationCs(n, cs, sn) * r0).transpose() * (*rots)[i];
      const Vector3d vee(0.5 * (e(2, 1) - e(1, 2)), 0.5 * (e(0, 2) - e(2, 0)),
                         0.5 * (e(1, 0) - e(0, 1)));
      const double sa = vee.norm();
      const double angle = std::atan2(sa, 0.5 * (e.trace() - 1.0));
      f.segment<3>(stride * i + 2) = rot_weight * (sa > 1e-12 ? angle / sa : 1.0) * vee;
    }
    return 0;
  }
};

std::optional<RevoluteModel> RefineCircle(const Data& d,
                                          const std::vector<bool>& in,
                                          const RevoluteModel& start,
                                          const ArticulationOptions& o) {
  std::vector<Vector3d> pts;
  std::vector<Matrix3d> rots;
  for (std::size_t i = 0; i < d.size(); ++i)
    if (in[i]) {
      pts.push_back(d.p[i]);
      if (d.has_rotation()) rots.push_back(d.R[i]);
    }
  if (pts.size() < 3) return std::nullopt;
  Eigen::NumericalDiff<CircleFunctor> functor;
  functor.pts = &pts;
  functor.rots = d.has_rotation() ? &rots : nullptr;
  functor.n0 = start.n;
  functor.R0 = start.R0;
  functor.rot_weight = o.position_sigma_m / o.orientation_sigma_rad;
  Basis(start.n, &functor.e1, &functor.e2);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(functor.inputs());
  x.head<3>() = start.c;
  x(5) = start.r;
  Eigen::LevenbergMarquardt<Eigen::NumericalDiff<CircleFunctor>> lm(functor);
  lm.parameters.maxfev = 400;
  lm.minimize(x);
  if (!x.allFinite()) return std::nullopt;
  RevoluteModel m;
  m.n = functor.Axis(x);
  m.r = std::fabs(x(5));
  if (d.has_rotation()) m.R0 = functor.Start(x);
  // The centre may slide along the axis (a gauge freedom): put it in the
  // plane of the inliers.
  Vector3d mean = Vector3d::Zero();
  for (const Vector3d& p : pts) mean += p;
  mean /= static_cast<double>(pts.size());
  const Vector3d c(x(0), x(1), x(2));
  m.c = c + (mean - c).dot(m.n) * m.n;
  return m;
}

// The rotation axis the orientations turn about (sum of the rotation vectors
// of each sample relative to the first, weighted by their angle), or nullopt
// when they do not turn by more than a few sigmas.
std::optional<Vector3d> RotationAxis(const Data& d, const ArticulationOptions& o) {
  if (!d.has_rotation()) return std::nullopt;
  Vector3d sum = Vector3d::Zero();
  double largest = 0.0;
  for (std::size_t i = 1; i < d.size(); ++i) {
    sum += d.turn[i];
    largest = std::max(largest, d.turn[i].norm());
  }
  if (largest < 4.0 * o.orientation_sigma_rad || sum.norm() < 1e-9) return std::nullopt;
  return sum.normalized();
}

// The circle of a door whose handle turns with it: with the turn angles
// theta_i measured from the orientations (about axis n, relative to sample
// 0; a constant error of sample 0 is absorbed by v), the positions satisfy
// p_i = c + Rot(n, theta_i) v, linear in the centre c and the offset v.
std::optional<RevoluteModel> CircleFromTurns(const Data& d,
                                             const std::vector<bool>& in,
                                             const Vector3d& n) {
  Vector3d e1, e2;
  Basis(n, &e1, &e2);
  int k = 0;
  double axial = 0.0;
  for (std::size_t i = 0; i < d.size(); ++i)
    if (in[i]) ++k, axial += d.p[i].dot(n);
  if (k < 2) return std::nullopt;
  // Normal equations of the 4-unknown linear fit (no allocation).
  Eigen::Matrix4d AtA = Eigen::Matrix4d::Zero();
  Eigen::Vector4d Atb = Eigen::Vector4d::Zero();
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (!in[i]) continue;
    const double th = d.turn[i].dot(n);
    const double cs = std::cos(th), sn = std::sin(th);
    const Eigen::Vector4d a1(1, 0, cs, -sn), a2(0, 1, sn, cs);
    AtA.noalias() += a1 * a1.transpose() + a2 * a2.transpose();
    Atb += d.p[i].dot(e1) * a1 + d.p[i].dot(e2) * a2;
  }
  const Eigen::Vector4d x = AtA.ldlt().solve(Atb);
  if (!x.allFinite()) return std::nullopt;
  RevoluteModel m;
  m.n = n;
  m.c = x(0) * e1 + x(1) * e2 + (axial / k) * n;
  m.r = std::hypot(x(2), x(3));
  return m;
}

template <typename Model>
struct Best {
  std::optional<Model> model;
  Score score;
};

// Keeps `m` in `best` when it explains the data better.
template <typename Model>
void Consider(Best<Model>& best, const Model& m, Score s) {
  if (!best.model || s.cost < best.score.cost) {
    best.model = m;
    best.score = std::move(s);
  }
}

// Sample consensus stops once a hypothesis from all-inlier samples has been
// drawn with 99.9% probability, given the best inlier fraction so far
// (Fischler and Bolles), after at least kMinHypotheses and at most `cap`.
constexpr int kMinHypotheses = 20;
bool EnoughHypotheses(int drawn, int cap, int inliers, std::size_t n, int sample_size) {
  if (drawn >= cap) return true;
  if (drawn < kMinHypotheses) return false;
  const double w = static_cast<double>(inliers) / static_cast<double>(n);
  const double all_in = std::pow(w, sample_size);
  if (all_in >= 1.0 - 1e-12) return true;
  if (all_in <= 1e-9) return false;
  return drawn >= std::log(1e-3) / std::log(1.0 - all_in);
}

ModelEvidence Evidence(const Scorer& sc, const Score& s, int params, std::size_t n) {
  ModelEvidence e;
  e.fitted = true;
  e.log_likelihood = sc.LogLikelihood(s.cost);
  e.parameters = params;
  e.bic = -2.0 * e.log_likelihood + params * std::log(static_cast<double>(n));
  e.inliers = s.inliers;
  e.rms_m = s.inliers > 0 ? std::sqrt(s.sum_sq_inlier / s.inliers) : 0.0;
  return e;
}

// The first inlier, and the last.
std::pair<std::size_t, std::size_t> InlierSpan(const std::vector<bool>& in) {
  std::size_t first = 0, last = 0;
  bool seen = false;
  for (std::size_t i = 0; i < in.size(); ++i)
    if (in[i]) {
      if (!seen) first = i;
      last = i;
      seen = true;
    }
  return {first, last};
}

double WrapPi(double a) {
  while (a > kPi) a -= 2.0 * kPi;
  while (a <= -kPi) a += 2.0 * kPi;
  return a;
}

nlohmann::ordered_json Json(const Vector3d& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::ordered_json EvidenceJson(const ModelEvidence& e) {
  if (!e.fitted) return {{"fitted", false}};
  return {{"fitted", true},
          {"bic", e.bic},
          {"log_likelihood", e.log_likelihood},
          {"parameters", e.parameters},
          {"rms_m", e.rms_m},
          {"inliers", e.inliers}};
}

}  // namespace

const char* JointModelTypeName(JointModelType type) {
  switch (type) {
    case JointModelType::kRigid:
      return "rigid";
    case JointModelType::kPrismatic:
      return "prismatic";
    case JointModelType::kRevolute:
      return "revolute";
  }
  return "rigid";
}

Status ArticulationOptions::Validate() const {
  if (!(position_sigma_m > 0.0) || !std::isfinite(position_sigma_m))
    return InvalidArgumentError(
        "articulation: position_sigma_m = " + std::to_string(position_sigma_m) +
        " must be a positive number of metres (the tracker's noise)");
  if (!(orientation_sigma_rad > 0.0) || !std::isfinite(orientation_sigma_rad))
    return InvalidArgumentError("articulation: orientation_sigma_rad = " +
                                std::to_string(orientation_sigma_rad) + " must be positive");
  if (!(gate_sigmas > 0.0) || !std::isfinite(gate_sigmas))
    return InvalidArgumentError("articulation: gate_sigmas = " + std::to_string(gate_sigmas) +
                                " must be positive (3.5 is usual)");
  if (ransac_iterations < 1)
    return InvalidArgumentError("articulation: ransac_iterations = " +
                                std::to_string(ransac_iterations) + " must be at least 1");
  return Status::Ok();
}

Vector3d ArticulationModel::PositionAt(double q) const {
  switch (type) {
    case JointModelType::kPrismatic:
      return start + q * axis;
    case JointModelType::kRevolute:
      return origin + RotationAbout(axis, q) * (start - origin);
    case JointModelType::kRigid:
      break;
  }
  return start;
}

Eigen::Isometry3d ArticulationModel::PoseAt(double q) const {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = PositionAt(q);
  const Matrix3d r0 =
      start_orientation ? start_orientation->toRotationMatrix() : Matrix3d::Identity();
  pose.linear() = type == JointModelType::kRevolute ? RotationAbout(axis, q) * r0 : r0;
  return pose;
}

double ArticulationModel::ConfigurationOf(const Vector3d& p) const {
  switch (type) {
    case JointModelType::kPrismatic:
      return (p - start).dot(axis);
    case JointModelType::kRevolute: {
      Vector3d a = start - origin, b = p - origin;
      a -= a.dot(axis) * axis;
      b -= b.dot(axis) * axis;
      return std::atan2(a.cross(b).dot(axis), a.dot(b));
    }
    case JointModelType::kRigid:
      break;
  }
  return 0.0;
}

std::vector<TrajectorySample> SamplesFromPoses(const std::vector<StampedPose>& poses) {
  std::vector<TrajectorySample> out;
  out.reserve(poses.size());
  for (const StampedPose& p : poses) {
    TrajectorySample s;
    s.timestamp = p.timestamp;
    s.position = p.pose.translation();
    s.orientation = Eigen::Quaterniond(p.pose.rotation());
    out.push_back(s);
  }
  return out;
}

Result<ArticulationModel> LearnArticulation(std::vector<TrajectorySample> samples,
                                            const ArticulationOptions& o) {
  SOMKB_RETURN_IF_ERROR(o.Validate());
  if (samples.size() < 3)
    return InvalidArgumentError("articulation: " + std::to_string(samples.size()) +
                                " trajectory samples; a model needs at least 3 (record the handle "
                                "while the part opens)");
  const bool rot = samples[0].orientation.has_value();
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const TrajectorySample& s = samples[i];
    const bool finite = std::isfinite(s.timestamp) && s.position.allFinite() &&
                        (!s.orientation || s.orientation->coeffs().allFinite());
    if (!finite)
      return InvalidArgumentError("articulation: sample " + std::to_string(i) +
                                  " is not finite (NaN or infinity); drop it from the trajectory");
    if (s.orientation.has_value() != rot)
      return InvalidArgumentError("articulation: sample " + std::to_string(i) +
                                  (rot ? " has no orientation" : " has an orientation") +
                                  " but sample 0 " + (rot ? "has one" : "has none") +
                                  "; give orientations for all samples or none");
    if (rot && s.orientation->norm() < 1e-9)
      return InvalidArgumentError("articulation: sample " + std::to_string(i) +
                                  " has a zero quaternion");
  }
  std::stable_sort(samples.begin(), samples.end(),
                   [](const TrajectorySample& a, const TrajectorySample& b) {
                     return a.timestamp < b.timestamp;
                   });
  Data d;
  for (const TrajectorySample& s : samples) {
    d.p.push_back(s.position);
    if (rot) d.R.push_back(s.orientation->normalized().toRotationMatrix());
  }
  for (std::size_t i = 0; rot && i < d.R.size(); ++i) {
    const Eigen::AngleAxisd aa(d.R[i] * d.R[0].transpose());
    d.turn.push_back(aa.angle() * aa.axis());
  }
  const std::size_t n = d.size();
  const Scorer sc(d, o);
  std::mt19937_64 rng(o.seed);
  std::uniform_int_distribution<std::size_t> pick(0, n - 1);
  const int rot_params = rot ? 3 : 0;
  const int moving = static_cast<int>(n);  // one configuration per sample

  // Rigid: samples are the hypotheses, then the inliers' mean.
  // At most 25 of them, evenly spread: a rigid trajectory is explained by
  // any of its samples, a moving one by none.
  Best<RigidModel> rigid;
  for (std::size_t i = 0; i < n; i += std::max<std::size_t>(1, n / 25)) {
    RigidModel m;
    m.c = d.p[i];
    if (rot) m.R0 = d.R[i];
    Consider(rigid, m, ScoreRigid(d, sc, m));
  }
  for (int it = 0; it < 3; ++it) {
    const RigidModel m = RefitRigid(d, rigid.score.inlier, *rigid.model);
    rigid.model = m;
    rigid.score = ScoreRigid(d, sc, m);
  }

  // Prismatic: lines through two samples, then the inliers' PCA line.
  Best<PrismaticModel> prism;
  for (int it = 0; !EnoughHypotheses(it, o.ransac_iterations, prism.score.inliers, n, 2); ++it) {
    const std::size_t i = pick(rng), j = pick(rng);
    const Vector3d v = d.p[j] - d.p[i];
    if (v.norm() < 2.0 * o.position_sigma_m) continue;
    PrismaticModel m;
    m.point = d.p[i];
    m.dir = v.normalized();
    if (rot) m.R0 = d.R[i];
    Consider(prism, m, ScorePrismatic(d, sc, m));
  }
  for (int it = 0; it < 3 && prism.model; ++it) {
    std::optional<PrismaticModel> m = RefitPrismatic(d, prism.score.inlier);
    if (!m) break;
    Score s = ScorePrismatic(d, sc, *m);
    if (s.cost > prism.score.cost) break;
    prism.model = *m;
    prism.score = std::move(s);
  }

  // Revolute: circles through three samples (and, with orientations, the
  // circle about the axis the handle turns about), then Levenberg-Marquardt.
  Best<RevoluteModel> revo;
  auto consider_circle = [&](RevoluteModel m, const std::vector<bool>& support) {
    if (!(m.r > 0.0) || !std::isfinite(m.r) || m.r > 1e3) return;
    if (rot) m.R0 = RevoluteR0(d, m, support);
    Consider(revo, m, ScoreRevolute(d, sc, m));
  };
  for (int it = 0; !EnoughHypotheses(it, o.ransac_iterations, revo.score.inliers, n, 3); ++it) {
    const std::size_t i = pick(rng), j = pick(rng), k = pick(rng);
    if (i == j || j == k || i == k) continue;
    const std::optional<RevoluteModel> m = CircleThrough(d.p[i], d.p[j], d.p[k]);
    if (!m) continue;
    std::vector<bool> support(n, false);
    support[i] = support[j] = support[k] = true;
    consider_circle(*m, support);
  }
  if (prism.model) {
    // A short arc looks like a line: the circle in the plane of the line's
    // inliers (their least-variance direction is the plane's normal).
    const std::vector<bool>& support = prism.score.inlier;
    Vector3d mean = Vector3d::Zero();
    int k = 0;
    for (std::size_t i = 0; i < n; ++i)
      if (support[i]) mean += d.p[i], ++k;
    if (k >= 3) {
      mean /= k;
      Matrix3d cov = Matrix3d::Zero();
      for (std::size_t i = 0; i < n; ++i)
        if (support[i]) cov += (d.p[i] - mean) * (d.p[i] - mean).transpose();
      Eigen::SelfAdjointEigenSolver<Matrix3d> eig(cov);
      if (std::optional<RevoluteModel> m = CircleAbout(d, support, eig.eigenvectors().col(0)))
        consider_circle(*m, support);
    }
  }
  if (const std::optional<Vector3d> axis = RotationAxis(d, o)) {
    // With orientations, two samples fix a circle about the turn axis; the
    // best is refitted on its inliers.
    for (int it = 0; !EnoughHypotheses(it, o.ransac_iterations, revo.score.inliers, n, 2); ++it) {
      std::vector<bool> support(n, false);
      const std::size_t i = pick(rng), j = pick(rng);
      if (i == j) continue;
      support[i] = support[j] = true;
      if (std::optional<RevoluteModel> m = CircleFromTurns(d, support, *axis))
        consider_circle(*m, support);
    }
    for (int it = 0; it < 2 && revo.model; ++it) {
      const std::vector<bool> support = revo.score.inlier;
      if (std::optional<RevoluteModel> m = CircleFromTurns(d, support, revo.model->n))
        consider_circle(*m, support);
    }
  }
  for (int it = 0; it < 3 && revo.model; ++it) {
    std::optional<RevoluteModel> m = RefineCircle(d, revo.score.inlier, *revo.model, o);
    if (!m) break;
    // R0 is re-estimated for the basis of the refined axis (angle 0 is its e1).
    if (rot) m->R0 = RevoluteR0(d, *m, revo.score.inlier);
    Score s = ScoreRevolute(d, sc, *m);
    if (s.cost > revo.score.cost) break;
    revo.model = *m;
    revo.score = std::move(s);
  }

  ArticulationModel out;
  out.samples = static_cast<int>(n);
  out.rigid = Evidence(sc, rigid.score, 3 + rot_params, n);
  if (prism.model) out.prismatic = Evidence(sc, prism.score, 4 + rot_params + moving, n);
  if (revo.model) out.revolute = Evidence(sc, revo.score, 6 + rot_params + moving, n);

  JointModelType type = JointModelType::kRigid;
  double best_bic = out.rigid.bic;
  if (out.prismatic.fitted && out.prismatic.bic < best_bic)
    type = JointModelType::kPrismatic, best_bic = out.prismatic.bic;
  if (out.revolute.fitted && out.revolute.bic < best_bic) type = JointModelType::kRevolute;
  out.type = type;

  switch (type) {
    case JointModelType::kRigid: {
      const RigidModel& m = *rigid.model;
      out.inlier = rigid.score.inlier;
      out.origin = out.start = m.c;
      if (rot) out.start_orientation = Eigen::Quaterniond(m.R0);
      out.rms_m = out.rigid.rms_m;
      out.inliers = out.rigid.inliers;
      return out;
    }
    case JointModelType::kPrismatic: {
      const PrismaticModel& m = *prism.model;
      out.inlier = prism.score.inlier;
      const auto [first, last] = InlierSpan(out.inlier);
      out.axis = m.dir;
      if ((d.p[last] - d.p[first]).dot(out.axis) < 0.0) out.axis = -out.axis;
      out.start = m.point + (d.p[first] - m.point).dot(out.axis) * out.axis;
      out.origin = out.start;
      if (rot) out.start_orientation = Eigen::Quaterniond(m.R0);
      out.rms_m = out.prismatic.rms_m;
      out.inliers = out.prismatic.inliers;
      break;
    }
    case JointModelType::kRevolute: {
      const RevoluteModel& m = *revo.model;
      out.inlier = revo.score.inlier;
      const auto [first, last] = InlierSpan(out.inlier);
      double dist = 0, theta_first = 0, theta_last = 0;
      CircleResidual(m, d.p[first], &dist, &theta_first);
      CircleResidual(m, d.p[last], &dist, &theta_last);
      out.axis = m.n;
      if (WrapPi(theta_last - theta_first) < 0.0) out.axis = -out.axis;
      out.origin = m.c;
      out.radius_m = m.r;
      Vector3d e1, e2;
      Basis(m.n, &e1, &e2);
      out.start = m.c + m.r * (std::cos(theta_first) * e1 + std::sin(theta_first) * e2);
      if (rot) out.start_orientation = Eigen::Quaterniond(RotationAbout(m.n, theta_first) * m.R0);
      out.rms_m = out.revolute.rms_m;
      out.inliers = out.revolute.inliers;
      break;
    }
  }
  // The opened range: the configurations of the inliers, unwrapped along
  // time so that a revolute opening past 180 degrees keeps counting, and
  // averaged over 5 neighbours in time, since the extreme of noisy samples
  // overshoots the true extreme by about two sigmas.
  std::vector<double> qs;
  double q_prev = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!out.inlier[i]) continue;
    double q = out.ConfigurationOf(d.p[i]);
    if (out.type == JointModelType::kRevolute) q = q_prev + WrapPi(q - q_prev);
    q_prev = q;
    qs.push_back(q);
  }
  out.lower = out.upper = 0.0;
  const int half = 2;
  for (int i = 0; i < static_cast<int>(qs.size()); ++i) {
    const int a = std::max(0, i - half), b = std::min(static_cast<int>(qs.size()) - 1, i + half);
    const double mean =
        std::accumulate(qs.begin() + a, qs.begin() + b + 1, 0.0) / static_cast<double>(b - a + 1);
    out.lower = std::min(out.lower, mean);
    out.upper = std::max(out.upper, mean);
  }
  return out;
}

std::string ArticulationModelJson(const ArticulationModel& m) {
  nlohmann::ordered_json j{{"type", JointModelTypeName(m.type)}};
  if (m.type != JointModelType::kRigid) j["axis"] = Json(m.axis);
  j["origin"] = Json(m.origin);
  if (m.type == JointModelType::kRevolute) j["radius_m"] = m.radius_m;
  j["lower"] = m.lower;
  j["upper"] = m.upper;
  j["unit"] = m.type == JointModelType::kRevolute ? "rad" : "m";
  j["rms_m"] = m.rms_m;
  j["inliers"] = m.inliers;
  j["samples"] = m.samples;
  j["evidence"] = {{"rigid", EvidenceJson(m.rigid)},
                   {"prismatic", EvidenceJson(m.prismatic)},
                   {"revolute", EvidenceJson(m.revolute)}};
  return j.dump();
}

std::string ArticulationModelText(const ArticulationModel& m) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(4);
  auto vec = [&](const Vector3d& v) { s << "[" << v.x() << ", " << v.y() << ", " << v.z() << "]"; };
  s << "type " << JointModelTypeName(m.type) << "\n";
  if (m.type != JointModelType::kRigid) {
    s << "axis ";
    vec(m.axis);
    s << "\n";
  }
  s << (m.type == JointModelType::kRevolute ? "origin " : "start ");
  vec(m.origin);
  s << "\n";
  if (m.type == JointModelType::kRevolute) s << "radius " << m.radius_m << " m\n";
  const char* unit = m.type == JointModelType::kRevolute ? " rad" : " m";
  s << "range " << m.lower << unit << " .. " << m.upper << unit;
  if (m.type == JointModelType::kRevolute)
    s << " (" << m.lower * 180.0 / kPi << " .. " << m.upper * 180.0 / kPi << " deg)";
  s << "\nresidual " << m.rms_m * 1000.0 << " mm rms, " << m.inliers << " of " << m.samples
    << " samples inliers\n";
  s.precision(1);
  auto ev = [&](const char* name, const ModelEvidence& e) {
    s << "bic " << name << " ";
    if (e.fitted)
      s << e.bic;
    else
      s << "not fitted";
    s << "\n";
  };
  ev("rigid", m.rigid);
  ev("prismatic", m.prismatic);
  ev("revolute", m.revolute);
  return s.str();
}

}  // namespace somkb::mapping
