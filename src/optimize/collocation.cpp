// Direct collocation of the minimum-energy move (docs/models.md, "Minimum-energy motion"):
// cubic Hermite elements in the path rate v (v and v' at N + 1 nodes, C1), the energy by 4-point
// Gauss quadrature on each element (exact for the linear model: a polynomial of degree 6), the
// limits at the nodes and the Gauss points, and max(P, 0) through slacks p >= P, p >= 0. Ipopt
// with exact, sparse first and second derivatives.
//
// (path model, duration, options, start) => (nodal v, v', objective, status)
#include "collocation.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

namespace ddmr::optimize_detail {

namespace {

constexpr double kGaussX[4] = {-0.86113631159405257522, -0.33998104358485626480,
                               0.33998104358485626480, 0.86113631159405257522};
constexpr double kGaussW[4] = {0.34785484513745385737, 0.65214515486254614263,
                               0.65214515486254614263, 0.34785484513745385737};

using Ipopt::Index;
using Ipopt::Number;

// A warm start's barrier parameter and bound pushes (the point is already near the solution).
constexpr double kWarmMu = 1e-6;
constexpr double kWarmPush = 1e-9;

/// A point where the profile is evaluated: its dofs and the weights that give v and v' there.
struct Point {
  int n = 0;             ///< dofs used: 2 (a node) or 4 (inside an element)
  int dof[4] = {0, 0, 0, 0};
  double cv[4] = {0, 0, 0, 0}, ca[4] = {0, 0, 0, 0};
  double w = 0.0;        ///< quadrature weight (0 at a node)
  int slack = -1;        ///< slack variable index, or -1
  int hidx[4][4] = {};   ///< entry of the Hessian's lower triangle for dofs (i, j), j <= i
};


/// Value, gradient (d/dv, d/da) and Hessian (vv, va, aa) of a function of (v, a) at a point.
struct Local {
  double f = 0, fv = 0, fa = 0, fvv = 0, fva = 0, faa = 0;
};

/// phi(P) composed with a function P of (v, a): d1 = phi'(P), d2 = phi''(P).
Local compose(const Local& P, double f, double d1, double d2) {
  Local r;
  r.f = f;
  r.fv = d1 * P.fv;
  r.fa = d1 * P.fa;
  r.fvv = d2 * P.fv * P.fv + d1 * P.fvv;
  r.fva = d2 * P.fv * P.fa + d1 * P.fva;
  r.faa = d2 * P.fa * P.fa + d1 * P.faa;
  return r;
}

Local minus(const Local& a, const Local& b) {
  return {a.f - b.f, a.fv - b.fv, a.fa - b.fa, a.fvv - b.fvv, a.fva - b.fva, a.faa - b.faa};
}

Local plus(const Local& a, const Local& b) {
  return {a.f + b.f, a.fv + b.fv, a.fa + b.fa, a.fvv + b.fvv, a.fva + b.fva, a.faa + b.faa};
}

/// The pack current I(x) at bus power x for resistance R, with I' and I'' (NaN beyond the
/// maximum power): R I^2 - E I + x = 0, I' = 1 / (E - 2 R I), I'' = 2 R I'^3.
struct PackCurrent {
  double I = 0, d1 = 0, d2 = 0;
};
PackCurrent pack_current(const PackModel& pk, double x, double R) {
  PackCurrent c;
  c.I = pk.current(x, R);
  c.d1 = 1.0 / (pk.E - 2.0 * R * c.I);
  c.d2 = 2.0 * R * c.d1 * c.d1 * c.d1;
  return c;
}

/// The constraint functions of one point, in row order (at most 9).
struct Rows {
  Local f[10];
  int n = 0;
  void push(const Local& l) { f[n++] = l; }
  const Local* begin() const { return f; }
  const Local* end() const { return f + n; }
};

class MinEnergyNlp : public Ipopt::TNLP {
 public:
  MinEnergyNlp(const PathModel& m, double T, const CollocationOptions& o,
               const std::vector<double>& v0, const std::vector<double>& a0)
      : m_(m), o_(o), v0_(v0), a0_(a0) {
    N_ = o.intervals;
    h_ = T / N_;
    ndof_ = 2 * (N_ + 1);
    // the slack p >= P + shift, p >= 0 carries max(., 0): the drawn objective, and with a pack
    // the charge's coulombic efficiency or a driver without regeneration
    if (o.pack && o.chemical) {
      slack_shift_ = o.pack->electronics_W;  // p >= P + P_e: the bus power's positive part
      slack_curved_ = true;
    }
    const bool slacks = o.pack && o.chemical
                            ? (!o.pack->regeneration || o.pack->eta_c < 1.0)
                            : o.eta < 1.0;
    voltage_rows_ = o.pack || o.voltage_limit > 0.0;
    // the left wheel a mirror of the right (a straight move, a rotation): i_L = s i_R and
    // V_L = s V_R, so its limit rows would repeat the right's, a rank-deficient Jacobian
    const double sg = m.g[1] == m.g[0] ? 1.0 : (m.g[1] == -m.g[0] ? -1.0 : 0.0);
    const bool mirror = sg != 0.0 && m.alpha[1] == sg * m.alpha[0] &&
                        m.kappa[1] == sg * m.kappa[0] && m.mu[1] == sg * m.mu[0] &&
                        m.load[1] == sg * m.load[0] && m.coulomb[1] == sg * m.coulomb[0];
    wheels_ = mirror ? 1 : 2;
    int nslack = 0;
    for (int k = 0; k <= N_; ++k) {
      Point p;
      p.n = 2;
      p.dof[0] = 2 * k;
      p.dof[1] = 2 * k + 1;
      p.cv[0] = 1.0;
      p.ca[1] = 1.0;
      points_.push_back(p);
    }
    // per element: the 4 Gauss points (energy and limits), then 3 points for the limits only,
    // between the Gauss points, where they leave the widest gaps (at most 0.13 h remain)
    constexpr double kLimitOnly[3] = {0.2, 0.5, 0.8};
    const bool limits = voltage_rows_ || o.current_limit > 0.0 || o.max_speed > 0.0 ||
                        o.max_accel > 0.0;
    for (int e = 0; e < N_; ++e) {
      for (int q = 0; q < (limits ? 7 : 4); ++q) {
        const bool gauss = q < 4;
        const double u = gauss ? 0.5 * (1.0 + kGaussX[q]) : kLimitOnly[q - 4];
        Point p;
        p.n = 4;
        for (int d = 0; d < 4; ++d) p.dof[d] = 2 * e + d;
        // Hermite basis: v = H00 v_k + h H10 a_k + H01 v_k+1 + h H11 a_k+1
        const double u2 = u * u, u3 = u2 * u;
        p.cv[0] = 2 * u3 - 3 * u2 + 1;
        p.cv[1] = h_ * (u3 - 2 * u2 + u);
        p.cv[2] = -2 * u3 + 3 * u2;
        p.cv[3] = h_ * (u3 - u2);
        p.ca[0] = (6 * u2 - 6 * u) / h_;
        p.ca[1] = 3 * u2 - 4 * u + 1;
        p.ca[2] = (-6 * u2 + 6 * u) / h_;
        p.ca[3] = 3 * u2 - 2 * u;
        p.w = gauss ? 0.5 * h_ * kGaussW[q] : 0.0;
        if (slacks && gauss) p.slack = ndof_ + nslack++;
        points_.push_back(p);
      }
    }
    nvar_ = ndof_ + nslack;
    // constraint rows: the distance, then per point the limits that are set
    rows_ = 1;
    for (Point& p : points_) {
      const int first = rows_;
      if (voltage_rows_) rows_ += o.pack ? 2 * wheels_ + 1 : wheels_;
      if (o.current_limit > 0.0) rows_ += wheels_;
      if (p.n == 4 && o.max_speed > 0.0) rows_ += 1;
      if (p.n == 4 && o.max_accel > 0.0) rows_ += 1;
      if (p.slack >= 0) rows_ += 1;
      row_of_.push_back(first);
    }
    // Hessian pattern: the lower triangle of every element's 4 x 4 block (nodes are inside one)
    for (int e = 0; e < N_; ++e)
      for (int i = 0; i < 4; ++i)
        for (int j = 0; j <= i; ++j) hess_index(2 * e + i, 2 * e + j);
    for (Point& p : points_)
      for (int i = 0; i < p.n; ++i)
        for (int j = 0; j < p.n; ++j)
          if (p.dof[j] <= p.dof[i]) p.hidx[i][j] = hess_.at({p.dof[i], p.dof[j]});
    // a curved objective in the slack: its diagonal entry
    if (slack_curved_)
      for (const Point& p : points_)
        if (p.slack >= 0) hess_index(p.slack, p.slack);
  }

  int iterations = 0;
  bool solved = false;
  double objective = 0.0;
  std::vector<double> v, a;
  std::vector<double> x_, z_L_, z_U_, lambda_;
  const CollocationResult* warm_ = nullptr;  ///< the primal-dual start, if any

  bool get_nlp_info(Index& n, Index& mrows, Index& nnz_jac, Index& nnz_h,
                    IndexStyleEnum& style) override {
    n = nvar_;
    mrows = rows_;
    nnz_jac = ndof_;  // the distance row touches every dof
    for (std::size_t k = 0; k < points_.size(); ++k) {
      const Point& p = points_[k];
      const int r = rows_after(k) - row_of_[k];
      nnz_jac += r * p.n + (p.slack >= 0 ? 1 : 0);
    }
    nnz_h = static_cast<Index>(hess_.size());
    style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* xl, Number* xu, Index, Number* gl, Number* gu) override {
    const double big = 1e19;
    for (Index i = 0; i < n; ++i) {
      xl[i] = -big;
      xu[i] = big;
    }
    for (int k = 0; k <= N_; ++k) {
      if (o_.max_speed > 0.0) {
        xl[2 * k] = -o_.max_speed;
        xu[2 * k] = o_.max_speed;
      }
      if (o_.max_accel > 0.0) {
        xl[2 * k + 1] = -o_.max_accel;
        xu[2 * k + 1] = o_.max_accel;
      }
    }
    xl[0] = xu[0] = 0.0;            // v(0) = 0
    xl[2 * N_] = xu[2 * N_] = 0.0;  // v(T) = 0
    for (const Point& p : points_)
      if (p.slack >= 0) xl[p.slack] = 0.0;
    gl[0] = gu[0] = m_.S;
    for (std::size_t k = 0; k < points_.size(); ++k) {
      int r = row_of_[k];
      const Point& p = points_[k];
      auto set = [&](double lo, double hi) {
        gl[r] = lo;
        gu[r] = hi;
        ++r;
      };
      if (voltage_rows_ && o_.pack) {
        for (int q = 0; q < 2 * wheels_; ++q) set(0.0, big);  // V_t -/+ V_j >= 0, each wheel
        set(o_.pack->cutoff_V, big);                           // V_t >= the pack's cutoff
      } else if (voltage_rows_) {
        for (int q = 0; q < wheels_; ++q) set(-o_.voltage_limit, o_.voltage_limit);
      }
      if (o_.current_limit > 0.0) {
        for (int q = 0; q < wheels_; ++q) set(-o_.current_limit, o_.current_limit);
      }
      if (p.n == 4 && o_.max_speed > 0.0) set(-o_.max_speed, o_.max_speed);
      if (p.n == 4 && o_.max_accel > 0.0) set(-o_.max_accel, o_.max_accel);
      if (p.slack >= 0) set(0.0, big);
    }
    return true;
  }

  bool get_starting_point(Index n, bool, Number* x, bool init_z, Number* z_L, Number* z_U,
                          Index m, bool init_lambda, Number* lambda) override {
    if (warm_ != nullptr) {
      std::copy(warm_->x.begin(), warm_->x.end(), x);
      if (init_z) {
        std::copy(warm_->z_L.begin(), warm_->z_L.end(), z_L);
        std::copy(warm_->z_U.begin(), warm_->z_U.end(), z_U);
      }
      if (init_lambda) std::copy(warm_->lambda.begin(), warm_->lambda.end(), lambda);
      (void)n;
      (void)m;
      return true;
    }
    for (int k = 0; k <= N_; ++k) {
      x[2 * k] = v0_[k];
      x[2 * k + 1] = a0_[k];
    }
    for (const Point& p : points_) {
      if (p.slack < 0) continue;
      double vv, aa;
      at(p, x, vv, aa);
      x[p.slack] = std::max(power(vv, aa).f + slack_shift_, 0.0) + 1e-3;
    }
    return true;
  }

  bool eval_f(Index, const Number* x, bool, Number& f) override {
    f = 0.0;
    for (const Point& p : points_) {
      if (p.w == 0.0) continue;
      double vv, aa;
      at(p, x, vv, aa);
      const Objective q = integrand(power(vv, aa), p.slack >= 0 ? x[p.slack] : 0.0);
      f += p.w * q.f;
    }
    return std::isfinite(f);
  }

  bool eval_grad_f(Index n, const Number* x, bool, Number* g) override {
    std::fill(g, g + n, 0.0);
    for (const Point& p : points_) {
      if (p.w == 0.0) continue;
      double vv, aa;
      at(p, x, vv, aa);
      const Objective q = integrand(power(vv, aa), p.slack >= 0 ? x[p.slack] : 0.0);
      for (int d = 0; d < p.n; ++d)
        g[p.dof[d]] += p.w * (q.P.fv * p.cv[d] + q.P.fa * p.ca[d]);
      if (p.slack >= 0) g[p.slack] += p.w * q.fp;
    }
    for (Index i = 0; i < n; ++i)
      if (!std::isfinite(g[i])) return false;
    return true;
  }

  bool eval_g(Index, const Number* x, bool, Index, Number* g) override {
    // distance: sum over elements of h (v_k + v_k+1) / 2 + h^2 (a_k - a_k+1) / 12
    double s = 0.0;
    for (int e = 0; e < N_; ++e)
      s += 0.5 * h_ * (x[2 * e] + x[2 * e + 2]) + h_ * h_ / 12.0 * (x[2 * e + 1] - x[2 * e + 3]);
    g[0] = s;
    for (std::size_t k = 0; k < points_.size(); ++k) {
      const Point& p = points_[k];
      double vv, aa;
      at(p, x, vv, aa);
      int r = row_of_[k];
      for (const Local& c : rows_at(p, vv, aa)) g[r++] = c.f;
      if (p.slack >= 0) g[r - 1] += x[p.slack];
    }
    for (int r = 0; r < rows_; ++r)
      if (!std::isfinite(g[r])) return false;
    return true;
  }

  bool eval_jac_g(Index, const Number* x, bool, Index, Index, Index* irow, Index* jcol,
                  Number* val) override {
    int z = 0;
    if (val == nullptr) {
      for (int i = 0; i < ndof_; ++i) {
        irow[z] = 0;
        jcol[z++] = i;
      }
      for (std::size_t k = 0; k < points_.size(); ++k) {
        const Point& p = points_[k];
        for (int r = row_of_[k]; r < rows_after(k); ++r) {
          for (int d = 0; d < p.n; ++d) {
            irow[z] = r;
            jcol[z++] = p.dof[d];
          }
        }
        if (p.slack >= 0) {
          irow[z] = rows_after(k) - 1;
          jcol[z++] = p.slack;
        }
      }
      return true;
    }
    for (int i = 0; i < ndof_; ++i) val[i] = 0.0;
    for (int e = 0; e < N_; ++e) {
      val[2 * e] += 0.5 * h_;
      val[2 * e + 2] += 0.5 * h_;
      val[2 * e + 1] += h_ * h_ / 12.0;
      val[2 * e + 3] -= h_ * h_ / 12.0;
    }
    z = ndof_;
    for (std::size_t k = 0; k < points_.size(); ++k) {
      const Point& p = points_[k];
      double vv, aa;
      at(p, x, vv, aa);
      for (const Local& c : rows_at(p, vv, aa))
        for (int d = 0; d < p.n; ++d) val[z++] = c.fv * p.cv[d] + c.fa * p.ca[d];
      if (p.slack >= 0) val[z++] = 1.0;
    }
    return true;
  }

  bool eval_h(Index, const Number* x, bool, Number obj_factor, Index, const Number* lambda, bool,
              Index, Index* irow, Index* jcol, Number* val) override {
    if (val == nullptr) {
      for (const auto& [ij, z] : hess_) {
        irow[z] = ij.first;
        jcol[z] = ij.second;
      }
      return true;
    }
    std::fill(val, val + hess_.size(), 0.0);
    for (std::size_t k = 0; k < points_.size(); ++k) {
      const Point& p = points_[k];
      double vv, aa;
      at(p, x, vv, aa);
      Local H;  // the second derivatives of obj_factor f + sum lambda g at this point
      if (p.w != 0.0) {
        const Objective q = integrand(power(vv, aa), p.slack >= 0 ? x[p.slack] : 0.0);
        add_hess(H, q.P, obj_factor * p.w);
        if (p.slack >= 0 && slack_curved_) val[hess_.at({p.slack, p.slack})] += obj_factor * p.w * q.fpp;
      }
      int r = row_of_[k];
      for (const Local& c : rows_at(p, vv, aa)) add_hess(H, c, lambda[r++]);
      if (H.fvv == 0.0 && H.fva == 0.0 && H.faa == 0.0) continue;
      for (int i = 0; i < p.n; ++i) {
        for (int j = 0; j < p.n; ++j) {
          const int di = p.dof[i], dj = p.dof[j];
          if (dj > di) continue;
          const double hij = H.fvv * p.cv[i] * p.cv[j] +
                             H.fva * (p.cv[i] * p.ca[j] + p.ca[i] * p.cv[j]) +
                             H.faa * p.ca[i] * p.ca[j];
          val[p.hidx[i][j]] += hij;
        }
      }
    }
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn status, Index n, const Number* x, const Number* z_L,
                         const Number* z_U, Index m, const Number*, const Number* lambda,
                         Number obj, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    solved = status == Ipopt::SUCCESS || status == Ipopt::STOP_AT_ACCEPTABLE_POINT;
    x_.assign(x, x + n);
    z_L_.assign(z_L, z_L + n);
    z_U_.assign(z_U, z_U + n);
    lambda_.assign(lambda, lambda + m);
    objective = obj;
    v.resize(N_ + 1);
    a.resize(N_ + 1);
    for (int k = 0; k <= N_; ++k) {
      v[k] = x[2 * k];
      a[k] = x[2 * k + 1];
    }
  }

 private:
  void hess_index(int i, int j) {
    if (j > i) std::swap(i, j);
    hess_.emplace(std::make_pair(i, j), static_cast<int>(hess_.size()));
  }

  int rows_after(std::size_t k) const {
    return k + 1 < row_of_.size() ? row_of_[k + 1] : rows_;
  }

  void at(const Point& p, const Number* x, double& vv, double& aa) const {
    vv = aa = 0.0;
    for (int d = 0; d < p.n; ++d) {
      vv += p.cv[d] * x[p.dof[d]];
      aa += p.ca[d] * x[p.dof[d]];
    }
  }

  static void add_hess(Local& H, const Local& c, double w) {
    H.fvv += w * c.fvv;
    H.fva += w * c.fva;
    H.faa += w * c.faa;
  }

  /// Current of wheel j as a function of (v, a), with its derivatives:
  /// i = G_eps(y) + mu v + c, y = alpha a + kappa v^2 + l, G_eps the smoothed gear
  /// (docs/models.md, "The power train in the optimizer").
  Local current(int j, double vv, double aa) const {
    const double y = m_.alpha[j] * aa + m_.kappa[j] * vv * vv + m_.load[j];
    const double yv = 2.0 * m_.kappa[j] * vv, ya = m_.alpha[j], yvv = 2.0 * m_.kappa[j];
    double G = y, G1 = 1.0, G2 = 0.0;
    if (m_.has_gear_loss()) {
      // G = c+ y + sigma c- (sqrt(y^2 + eps^2) - eps)
      const double cp = 0.5 * (1.0 / m_.eta_f + m_.eta_b), cm = 0.5 * (1.0 / m_.eta_f - m_.eta_b);
      const double eps = o_.gear_smoothing, rt = std::sqrt(y * y + eps * eps);
      G = cp * y + m_.sigma[j] * cm * (rt - eps);
      G1 = cp + m_.sigma[j] * cm * y / rt;
      G2 = m_.sigma[j] * cm * eps * eps / (rt * rt * rt);
    }
    Local i;
    i.f = G + m_.mu[j] * vv + m_.coulomb[j];
    i.fv = G1 * yv + m_.mu[j];
    i.fa = G1 * ya;
    i.fvv = G2 * yv * yv + G1 * yvv;
    i.fva = G2 * yv * ya;
    i.faa = G2 * ya * ya;
    return i;
  }

  /// Voltage of wheel j: V = R i + K_e' g_j v.
  Local voltage(int j, const Local& i, double vv) const {
    Local V;
    V.f = m_.R * i.f + m_.Ke * m_.g[j] * vv;
    V.fv = m_.R * i.fv + m_.Ke * m_.g[j];
    V.fa = m_.R * i.fa;
    V.fvv = m_.R * i.fvv;
    V.fva = m_.R * i.fva;
    V.faa = m_.R * i.faa;
    return V;
  }

  /// The objective's integrand at a point, phi(P, p), as a function of (v, a) (P: its
  /// derivatives in v, a) and of the slack p (fp, fpp).
  struct Objective {
    double f = 0.0;
    Local P;
    double fp = 0.0, fpp = 0.0;
  };
  Objective integrand(const Local& P, double slack) const {
    Objective q;
    if (!(o_.pack && o_.chemical)) {
      // eta P + (1 - eta) p
      q.f = o_.eta * P.f + (1.0 - o_.eta) * slack;
      q.P = compose(P, q.f, o_.eta, 0.0);
      q.fp = 1.0 - o_.eta;
      return q;
    }
    // the chemical power h(x) = E I(x; R_E) (docs/models.md, "A battery in the optimizer")
    const PackModel& pk = *o_.pack;
    auto h = [&](double x) {
      const PackCurrent c = pack_current(pk, x, pk.R_energy);
      return PackCurrent{pk.E * c.I, pk.E * c.d1, pk.E * c.d2};
    };
    if (!pk.regeneration) {
      // h(p), p >= P + P_e, p >= 0: the braking power feeds the electronics, the rest is burnt
      const PackCurrent s = h(slack);
      q.f = s.I;
      q.fp = s.d1;
      q.fpp = s.d2;
      return q;
    }
    // eta_c h(P + P_e) + (1 - eta_c) h(p), p >= P + P_e, p >= 0
    const PackCurrent b = h(P.f + pk.electronics_W);
    const double w = pk.eta_c < 1.0 ? pk.eta_c : 1.0;
    q.P = compose(P, w * b.I, w * b.d1, w * b.d2);
    q.f = q.P.f;
    if (pk.eta_c < 1.0) {
      const PackCurrent s = h(slack);
      q.f += (1.0 - w) * s.I;
      q.fp = (1.0 - w) * s.d1;
      q.fpp = (1.0 - w) * s.d2;
    }
    return q;
  }

  /// The pack's terminal voltage as a function of (v, a), at motor power P.
  Local terminal_voltage(const Local& P) const {
    const PackModel& pk = *o_.pack;
    const PackCurrent c = pack_current(pk, P.f + pk.electronics_W, pk.R_voltage);
    return compose(P, pk.E - pk.R_voltage * c.I, -pk.R_voltage * c.d1, -pk.R_voltage * c.d2);
  }

  /// Motor power P = sum V_j i_j with its derivatives.
  Local power(double vv, double aa) const {
    Local P;
    for (int j = 0; j < 2; ++j) {
      const Local i = current(j, vv, aa), V = voltage(j, i, vv);
      P.f += V.f * i.f;
      P.fv += V.fv * i.f + V.f * i.fv;
      P.fa += V.fa * i.f + V.f * i.fa;
      P.fvv += V.fvv * i.f + 2.0 * V.fv * i.fv + V.f * i.fvv;
      P.fva += V.fva * i.f + V.fv * i.fa + V.fa * i.fv + V.f * i.fva;
      P.faa += V.faa * i.f + 2.0 * V.fa * i.fa + V.f * i.faa;
    }
    return P;
  }

  /// The constraint functions of a point, in row order (the slack row without its + p term).
  Rows rows_at(const Point& p, double vv, double aa) const {
    Rows out;
    const Local iR = current(0, vv, aa), iL = current(1, vv, aa);
    if (voltage_rows_ && o_.pack) {
      const Local Vt = terminal_voltage(power(vv, aa));
      const Local Vs[2] = {voltage(0, iR, vv), voltage(1, iL, vv)};
      for (int j = 0; j < wheels_; ++j) {
        const Local& V = Vs[j];
        out.push(minus(Vt, V));
        out.push(plus(Vt, V));
      }
      out.push(Vt);
    } else if (voltage_rows_) {
      out.push(voltage(0, iR, vv));
      if (wheels_ == 2) out.push(voltage(1, iL, vv));
    }
    if (o_.current_limit > 0.0) {
      out.push(iR);
      if (wheels_ == 2) out.push(iL);
    }
    if (p.n == 4 && o_.max_speed > 0.0) {
      Local s;
      s.f = vv;
      s.fv = 1.0;
      out.push(s);
    }
    if (p.n == 4 && o_.max_accel > 0.0) {
      Local s;
      s.f = aa;
      s.fa = 1.0;
      out.push(s);
    }
    if (p.slack >= 0) {
      // p - P - shift >= 0
      Local P = power(vv, aa);
      P.f = -P.f - slack_shift_;
      P.fv = -P.fv;
      P.fa = -P.fa;
      P.fvv = -P.fvv;
      P.fva = -P.fva;
      P.faa = -P.faa;
      out.push(P);
    }
    return out;
  }

  PathModel m_;
  CollocationOptions o_;
  std::vector<double> v0_, a0_;
  int N_ = 0, ndof_ = 0, nvar_ = 0, rows_ = 0;
  double slack_shift_ = 0.0;    ///< the slack's row is p - P - shift >= 0
  bool slack_curved_ = false;   ///< the objective is nonlinear in the slack (a pack)
  bool voltage_rows_ = false;   ///< the voltage limit (or the pack's terminal voltage) is set
  int wheels_ = 2;              ///< wheels with limit rows: 1 when the left mirrors the right
  double h_ = 0.0;
  std::vector<Point> points_;
  std::vector<int> row_of_;
  std::map<std::pair<int, int>, int> hess_;
};

}  // namespace

CollocationResult solve_collocation(const PathModel& m, double T, const CollocationOptions& o,
                                    const std::vector<double>& v0, const std::vector<double>& a0,
                                    const CollocationResult* warm) {
  Ipopt::SmartPtr<MinEnergyNlp> nlp = new MinEnergyNlp(m, T, o, v0, a0);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetNumericValue("tol", o.tolerance);
  app->Options()->SetIntegerValue("max_iter", o.max_iterations);
  app->Options()->SetStringValue("mu_strategy", "adaptive");
  if (warm != nullptr && !warm->x.empty()) {
    nlp->warm_ = warm;
    app->Options()->SetStringValue("warm_start_init_point", "yes");
    app->Options()->SetNumericValue("warm_start_bound_push", kWarmPush);
    app->Options()->SetNumericValue("warm_start_mult_bound_push", kWarmPush);
    app->Options()->SetNumericValue("mu_init", kWarmMu);
    // from a point this close the adaptive barrier's probing costs more than it finds
    app->Options()->SetStringValue("mu_strategy", "monotone");
  }
  CollocationResult r;
  if (app->Initialize() != Ipopt::Solve_Succeeded) {
    r.message = "Ipopt failed to initialise";
    return r;
  }
  const Ipopt::ApplicationReturnStatus st = app->OptimizeTNLP(nlp);
  r.ok = nlp->solved;
  r.infeasible = st == Ipopt::Infeasible_Problem_Detected;
  r.objective = nlp->objective;
  r.v = nlp->v;
  r.a = nlp->a;
  r.x = std::move(nlp->x_);
  r.z_L = std::move(nlp->z_L_);
  r.z_U = std::move(nlp->z_U_);
  r.lambda = std::move(nlp->lambda_);
  if (const auto stats = app->Statistics(); Ipopt::IsValid(stats))
    r.iterations = stats->IterationCount();
  if (!r.ok) r.message = "Ipopt did not converge (status " + std::to_string(static_cast<int>(st)) + ")";
  return r;
}

double hermite_rate(const std::vector<double>& v, const std::vector<double>& a, double T,
                    double t, double* accel) {
  const int N = static_cast<int>(v.size()) - 1;
  if (t <= 0.0 || t >= T) {
    if (accel) *accel = (t == 0.0 ? a.front() : (t == T ? a.back() : 0.0));
    return 0.0;
  }
  const double h = T / N;
  int e = std::min(N - 1, static_cast<int>(t / h));
  const double u = t / h - e, u2 = u * u, u3 = u2 * u;
  const double r = (2 * u3 - 3 * u2 + 1) * v[e] + h * (u3 - 2 * u2 + u) * a[e] +
                   (-2 * u3 + 3 * u2) * v[e + 1] + h * (u3 - u2) * a[e + 1];
  if (accel) {
    *accel = (6 * u2 - 6 * u) / h * v[e] + (3 * u2 - 4 * u + 1) * a[e] +
             (-6 * u2 + 6 * u) / h * v[e + 1] + (3 * u2 - 2 * u) * a[e + 1];
  }
  return r;
}

}  // namespace ddmr::optimize_detail
