#include "core/design/place.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include "core/design/checks.h"

namespace maglev::core::design {
namespace {

using namespace detail;  // shape, format, relative_sigma_min of checks.h
using Complex = std::complex<double>;

// Orthonormal basis of ker(M) (M is r×n) from the right singular vectors whose singular value is
// below tol·σ_max; expected_dim says how many to take when rounding blurs the gap.
Eigen::MatrixXcd kernel_basis(const Eigen::MatrixXcd& M, Eigen::Index expected_dim) {
  const Eigen::Index n = M.cols();
  if (M.rows() == 0) return Eigen::MatrixXcd::Identity(n, n);
  const Eigen::JacobiSVD<Eigen::MatrixXcd> svd(M, Eigen::ComputeFullV);
  return svd.matrixV().rightCols(expected_dim);
}

}  // namespace

PlaceResult place(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                  const std::vector<Complex>& poles, const PlaceOptions& options) {
  const Eigen::Index n = A.rows();
  if (n == 0 || A.cols() != n) {
    throw std::invalid_argument("place: A must be square and non-empty, got " + shape(A));
  }
  if (B.rows() != n || B.cols() == 0) {
    throw std::invalid_argument("place: B must be " + std::to_string(n) + "xm, m >= 1, got " +
                                shape(B));
  }
  if (!A.allFinite() || !B.allFinite()) {
    throw std::invalid_argument("place: A and B must be finite");
  }
  if (static_cast<Eigen::Index>(poles.size()) != n) {
    throw std::invalid_argument("place: need " + std::to_string(n) + " poles, got " +
                                std::to_string(poles.size()));
  }
  const double tol = options.tolerance;
  for (const Complex p : poles) {
    if (!std::isfinite(p.real()) || !std::isfinite(p.imag())) {
      throw std::invalid_argument("place: pole " + format(p) + " is not finite");
    }
  }

  // rank(B) and the split B = [U0 U1]·[Z; 0] (U0: n×r, Z: r×m).
  const Eigen::JacobiSVD<Eigen::MatrixXd> bsvd(B, Eigen::ComputeFullU | Eigen::ComputeThinV);
  const Eigen::VectorXd bs = bsvd.singularValues();
  Eigen::Index r = 0;
  for (Eigen::Index i = 0; i < bs.size(); ++i) r += bs[i] > tol * bs[0] ? 1 : 0;
  if (r == 0) throw std::invalid_argument("place: B is zero, nothing can be placed");
  const Eigen::MatrixXd U0 = bsvd.matrixU().leftCols(r);
  const Eigen::MatrixXd U1 = bsvd.matrixU().rightCols(n - r);
  const Eigen::MatrixXd Z = U0.transpose() * B;

  // Controllability by PBH on every eigenvalue of A: an uncontrollable mode stays put.
  {
    const Eigen::ComplexEigenSolver<Eigen::MatrixXcd> eig(A.cast<Complex>(), false);
    for (Eigen::Index j = 0; j < n; ++j) {
      const Complex lambda = eig.eigenvalues()[j];
      Eigen::MatrixXcd pbh(n, n + B.cols());
      Eigen::MatrixXcd shifted = -A.cast<Complex>();
      shifted.diagonal().array() += lambda;
      pbh << shifted, B.cast<Complex>();
      if (relative_sigma_min(pbh) <= tol) {
        throw std::invalid_argument("place: (A, B) is not controllable: the mode at " +
                                    format(lambda) + " cannot be moved by B");
      }
    }
  }

  // Pair each complex pole with its conjugate (the closed loop is real), and count repeats.
  const double scale = std::max(
      1.0, std::abs(*std::max_element(poles.begin(), poles.end(), [](Complex a, Complex b) {
        return std::abs(a) < std::abs(b);
      })));
  auto same = [&](Complex a, Complex b) { return std::abs(a - b) <= tol * scale; };
  std::vector<Complex> lam(poles.begin(), poles.end());
  std::vector<int> partner(static_cast<std::size_t>(n), -1);  // −1: real pole
  {
    std::vector<bool> used(static_cast<std::size_t>(n), false);
    for (Eigen::Index j = 0; j < n; ++j) {
      const auto uj = static_cast<std::size_t>(j);
      if (used[uj]) continue;
      if (std::abs(lam[uj].imag()) <= tol * scale) {
        lam[uj] = lam[uj].real();
        used[uj] = true;
        continue;
      }
      bool found = false;
      for (Eigen::Index k = j + 1; k < n && !found; ++k) {
        const auto uk = static_cast<std::size_t>(k);
        if (!used[uk] && same(lam[uk], std::conj(lam[uj]))) {
          lam[uk] = std::conj(lam[uj]);  // make the pair exact
          partner[uj] = static_cast<int>(k);
          partner[uk] = static_cast<int>(j);
          used[uj] = used[uk] = true;
          found = true;
        }
      }
      if (!found) {
        throw std::invalid_argument("place: poles are not closed under conjugation: " +
                                    format(lam[uj]) + " has no conjugate partner");
      }
    }
  }
  for (Eigen::Index j = 0; j < n; ++j) {
    Eigen::Index count = 0;
    for (Eigen::Index k = 0; k < n; ++k) {
      if (same(lam[static_cast<std::size_t>(k)], lam[static_cast<std::size_t>(j)])) ++count;
    }
    if (count > r) {
      throw std::invalid_argument("place: pole " + format(lam[static_cast<std::size_t>(j)]) +
                                  " is repeated " + std::to_string(count) +
                                  " times, more than rank(B) = " + std::to_string(r));
    }
  }

  // S_j = ker U1ᴴ(A − λ_j I): the eigenvectors A − B·K can have for λ_j (dimension r). The start
  // vector in S_j is a fixed pseudo-random combination, different for every j, so that repeated
  // poles start with independent eigenvectors (the sweeps keep them so) and the result is
  // reproducible.
  std::mt19937 rng(12345);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<Eigen::MatrixXcd> S(static_cast<std::size_t>(n));
  Eigen::MatrixXcd X(n, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    const auto uj = static_cast<std::size_t>(j);
    if (partner[uj] < 0) {
      // Real pole: a real basis, so that its eigenvector (and K) stays real.
      Eigen::MatrixXd shifted = A;
      shifted.diagonal().array() -= lam[uj].real();
      const Eigen::MatrixXd M = U1.transpose() * shifted;
      S[uj] = M.rows() == 0
                  ? Eigen::MatrixXcd::Identity(n, n)
                  : Eigen::MatrixXcd(Eigen::JacobiSVD<Eigen::MatrixXd>(M, Eigen::ComputeFullV)
                                         .matrixV()
                                         .rightCols(r)
                                         .cast<Complex>());
    } else {
      Eigen::MatrixXcd shifted = A.cast<Complex>();
      shifted.diagonal().array() -= lam[uj];
      S[uj] = kernel_basis(U1.transpose().cast<Complex>() * shifted, r);
    }
    Eigen::VectorXcd c(r);
    for (Eigen::Index i = 0; i < r; ++i) {
      c[i] = partner[uj] < 0 ? Complex(normal(rng), 0.0) : Complex(normal(rng), normal(rng));
    }
    X.col(j) = (S[uj] * c).normalized();
  }
  for (Eigen::Index j = 0; j < n; ++j) {
    const int p = partner[static_cast<std::size_t>(j)];
    if (p > j) X.col(p) = X.col(j).conjugate();
  }

  PlaceResult result;
  // KNV method 0: replace x_j by the unit vector of S_j closest to the normal of the hyperplane
  // spanned by the other eigenvectors, which increases |det X| monotonically (for real poles).
  {
    for (int sweep = 0; sweep < options.max_sweeps; ++sweep) {
      double moved = 0.0;
      for (Eigen::Index j = 0; j < n; ++j) {
        const int p = partner[static_cast<std::size_t>(j)];
        if (p >= 0 && p < j) continue;  // set from its partner
        Eigen::MatrixXcd others(n, n - 1);
        for (Eigen::Index k = 0, c = 0; k < n; ++k) {
          if (k != j) others.col(c++) = X.col(k);
        }
        const Eigen::HouseholderQR<Eigen::MatrixXcd> qr(others);
        const Eigen::VectorXcd y =
            (qr.householderQ() * Eigen::MatrixXcd::Identity(n, n)).col(n - 1);
        const Eigen::MatrixXcd& Sj = S[static_cast<std::size_t>(j)];
        Eigen::VectorXcd x;
        if (p < 0) {
          // Keep a real pole's vector real: project Re y or Im y, whichever lies more in S_j.
          const Eigen::VectorXcd yr = y.real().cast<Complex>(), yi = y.imag().cast<Complex>();
          const Eigen::VectorXcd xr = Sj * (Sj.adjoint() * yr), xi = Sj * (Sj.adjoint() * yi);
          x = xr.norm() >= xi.norm() ? xr : xi;
          x = x.real().cast<Complex>();
        } else {
          x = Sj * (Sj.adjoint() * y);
        }
        const double norm = x.norm();
        if (!(norm > 1e-14)) continue;  // y ⟂ S_j: keep the current vector
        x /= norm;
        // The sign (phase) of x is free; align it with the old vector so "moved" measures change.
        const Complex phase = X.col(j).dot(x);
        if (std::abs(phase) > 0.0) x *= std::conj(phase) / std::abs(phase);
        moved = std::max(moved, (x - X.col(j)).norm());
        X.col(j) = x;
        if (p >= 0) X.col(p) = x.conjugate();
      }
      result.sweeps = sweep + 1;
      if (moved <= options.sweep_tolerance) break;
    }
  }

  // A − B·K = X·Λ·X⁻¹ =: M, read from Xᵀ·Mᵀ = (X·Λ)ᵀ; M is real because X and Λ are
  // conjugation-closed. Then B·K = A − M, i.e. Z·K = U0ᵀ(A − M) (U1ᵀ(A − M) = 0 by the choice of
  // S_j), solved in the least-norm sense when B has dependent columns.
  const Eigen::MatrixXcd Xt = X.transpose();
  const Eigen::PartialPivLU<Eigen::MatrixXcd> xlu(Xt);
  Eigen::MatrixXcd XL = X;
  for (Eigen::Index j = 0; j < n; ++j) XL.col(j) *= lam[static_cast<std::size_t>(j)];
  const Eigen::MatrixXcd XLt = XL.transpose();
  const Eigen::MatrixXd M = xlu.solve(XLt).transpose().real();
  result.K = Z.completeOrthogonalDecomposition().solve(U0.transpose() * (A - M));
  result.closed_loop_poles = (A - B * result.K).eigenvalues();
  const Eigen::VectorXd xs = Eigen::JacobiSVD<Eigen::MatrixXcd>(X).singularValues();
  result.eigenvector_condition = xs[0] / xs[n - 1];
  return result;
}

}  // namespace maglev::core::design
