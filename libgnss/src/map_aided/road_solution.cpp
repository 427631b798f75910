#include "gnss/map_aided/road_solution.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <stdexcept>
#include <string>

#include "gnss/integrity/linear_system.hpp"

namespace urbantoll::gnss {
namespace {

// Candidates start within metres of their solution and the range is nearly linear in the
// position over that distance: 3 iterations reach 1e-4 m; 8 is a safe ceiling.
constexpr int kMaxIterations = 8;
constexpr double kConvergence_m = 1e-4;

using Theta = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxUnknowns, 1>;

/// Clock columns: one per clock group the observations use, after the position parameters.
struct ClockColumns {
  std::array<int, kSystemCount> col{};
  int unknowns = 0;
  ClockColumns(const RoadObservations& obs, int first) {
    col.fill(-1);
    unknowns = first;
    for (const RoadObservation& o : obs)
      if (col[o.clock_group] < 0) col[o.clock_group] = unknowns++;
  }
};

Eigen::Vector3d position_of(const RoadLeastSquares& p, const Theta& theta) {
  Eigen::Vector3d x = p.p0_enu;
  for (int c = 0; c < p.position_parameters; ++c) x += theta(c) * p.basis.col(c);
  return x;
}

/// Normal equations at theta; returns the weighted sum of squares there.
double linearise(const RoadObservations& obs, const RoadLeastSquares& p, const ClockColumns& cc,
                 const Theta& theta, NormalMatrix& n, Theta& b, RoadSolution* out) {
  const int u = cc.unknowns, k = p.position_parameters;
  n.setZero(u, u);
  b.setZero(u);
  const Eigen::Vector3d x = position_of(p, theta);
  double sse = 0.0;
  // A row has k position entries and a 1 in its clock's column: accumulated entry by entry (a
  // dense outer product of the 9-wide row costs 4 times as much).
  std::array<double, 3> hp{};
  for (std::size_t i = 0; i < obs.size(); ++i) {
    const RoadObservation& o = obs[i];
    const Eigen::Vector3d los = o.sat_enu - x;
    const double rho = los.norm();
    const Eigen::Vector3d e = los / rho;
    const int col = cc.col[o.clock_group];
    const double r = o.range_m - rho - theta(col);
    const double w = 1.0 / (o.sigma_m * o.sigma_m);
    for (int c = 0; c < k; ++c) hp[c] = -e.dot(p.basis.col(c));
    for (int c = 0; c < k; ++c) {
      for (int d = 0; d < k; ++d) n(c, d) += w * hp[c] * hp[d];
      n(c, col) += w * hp[c];
      n(col, c) += w * hp[c];
      b(c) += w * r * hp[c];
    }
    n(col, col) += w;
    b(col) += w * r;
    sse += w * r * r;
    if (out) {
      out->residual_m.push_back(r);
      out->input_index.push_back(o.index);
    }
  }
  if (p.plane_sigma_m > 0.0) {
    const double w = 1.0 / (p.plane_sigma_m * p.plane_sigma_m);
    const double r = -p.plane_normal.dot(x - p.p0_enu);
    for (int c = 0; c < k; ++c) hp[c] = p.plane_normal.dot(p.basis.col(c));
    for (int c = 0; c < k; ++c) {
      for (int d = 0; d < k; ++d) n(c, d) += w * hp[c] * hp[d];
      b(c) += w * r * hp[c];
    }
    sse += w * r * r;
  }
  if (p.prior.sigma_h_m > 0.0)
    for (int a = 0; a < 3; ++a) {
      const double sigma = a < 2 ? p.prior.sigma_h_m : p.prior.sigma_v_m;
      const double w = 1.0 / (sigma * sigma);
      const double r = p.prior.enu(a) - x(a);
      for (int c = 0; c < k; ++c) hp[c] = p.basis(a, c);
      for (int c = 0; c < k; ++c) {
        for (int d = 0; d < k; ++d) n(c, d) += w * hp[c] * hp[d];
        b(c) += w * r * hp[c];
      }
    }
  return sse;
}

/// Clocks that start the iteration: the mean range misfit of each group at the start position.
void start_clocks(const RoadObservations& obs, const RoadLeastSquares& p, const ClockColumns& cc,
                  Theta& theta) {
  std::array<double, kSystemCount> sum{};
  std::array<int, kSystemCount> count{};
  const Eigen::Vector3d x = position_of(p, theta);
  for (const RoadObservation& o : obs) {
    sum[o.clock_group] += o.range_m - (o.sat_enu - x).norm();
    ++count[o.clock_group];
  }
  for (int g = 0; g < kSystemCount; ++g)
    if (cc.col[g] >= 0) theta(cc.col[g]) = sum[g] / count[g];
}

}  // namespace

const char* to_string(RoadMethod m) { return m == RoadMethod::UnknownElimination ? "elimination" : "fusion"; }

RoadMethod road_method_from_string(const std::string& s) {
  if (s == "elimination") return RoadMethod::UnknownElimination;
  if (s == "fusion") return RoadMethod::PlaneFusion;
  throw std::invalid_argument("unknown road method '" + s + "' (elimination|fusion)");
}

RoadSolution solve_road_least_squares(const RoadObservations& obs, const RoadLeastSquares& p,
                                      const RoadPlane& plane, const LocalTangentFrame& frame) {
  RoadSolution sol;
  const ClockColumns cc(obs, p.position_parameters);
  sol.rows = static_cast<int>(obs.size());
  sol.unknowns = cc.unknowns;
  sol.dof = sol.rows + (p.plane_sigma_m > 0.0 ? 1 : 0) - sol.unknowns;
  if (sol.dof < 0) return sol;
  // Step 1: the start on the constraint, and the clocks it implies.
  Theta theta = Theta::Zero(cc.unknowns);
  const Eigen::Vector3d d0 = p.start_enu - p.p0_enu;
  for (int c = 0; c < p.position_parameters; ++c) theta(c) = d0.dot(p.basis.col(c));
  start_clocks(obs, p, cc, theta);
  // Step 2: Gauss-Newton.
  NormalMatrix n;
  Theta b;
  Eigen::LDLT<NormalMatrix> ldlt;
  bool converged = false;
  for (sol.iterations = 1; sol.iterations <= kMaxIterations; ++sol.iterations) {
    linearise(obs, p, cc, theta, n, b, nullptr);
    ldlt.compute(n);
    if (ldlt.info() != Eigen::Success || !(ldlt.rcond() > 1e-12)) return sol;
    const Theta step = ldlt.solve(b);
    if (!step.allFinite()) return sol;
    theta += step;
    if (step.head(p.position_parameters).norm() < kConvergence_m) {
      converged = true;
      break;
    }
  }
  if (!converged) return sol;
  // Step 3: residuals, clocks and covariance at the solution.
  sol.weighted_sse = linearise(obs, p, cc, theta, n, b, &sol);
  ldlt.compute(n);
  const NormalMatrix cov = ldlt.solve(NormalMatrix::Identity(cc.unknowns, cc.unknowns));
  Eigen::Matrix3d basis_k = Eigen::Matrix3d::Zero();
  for (int c = 0; c < p.position_parameters; ++c) basis_k.col(c) = p.basis.col(c);
  sol.position_cov_enu = basis_k.leftCols(p.position_parameters) *
                         cov.topLeftCorner(p.position_parameters, p.position_parameters) *
                         basis_k.leftCols(p.position_parameters).transpose();
  for (int g = 0; g < kSystemCount; ++g)
    if (cc.col[g] >= 0) {
      sol.clock_m[g] = theta(cc.col[g]);
      sol.clock_systems |= 1u << g;
    }
  sol.position_enu = position_of(p, theta);
  sol.position_m = frame.ecef(sol.position_enu);
  sol.on_road = plane.project(sol.position_enu);
  sol.valid = sol.position_m.allFinite();
  return sol;
}

}  // namespace urbantoll::gnss
