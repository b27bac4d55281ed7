#include "neuromech/optim/static_optimization_ipopt.hpp"

#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>
#include <algorithm>
#include <cmath>

#include "neuromech/core/error.hpp"

namespace neuromech {

namespace {
using Ipopt::Index;
using Ipopt::Number;

// The problem of one solve; the matrices are views valid during OptimizeTNLP.
class SOProblem : public Ipopt::TNLP {
  public:
    const double* A = nullptr;  // column-major m x n
    const double *b = nullptr, *w = nullptr, *lo = nullptr, *hi = nullptr;
    double* x0 = nullptr;
    int m = 0, n = 0;
    double p = 2.0;
    Ipopt::SolverReturn solverStatus = Ipopt::UNASSIGNED;
    int iterations = 0;

    bool get_nlp_info(Index& nv, Index& nc, Index& nnzJ, Index& nnzH,
                      IndexStyleEnum& style) override {
        nv = n;
        nc = m;
        nnzJ = m * n;
        nnzH = n;
        style = C_STYLE;
        return true;
    }
    bool get_bounds_info(Index, Number* xl, Number* xu, Index, Number* gl, Number* gu) override {
        for (int i = 0; i < n; ++i) {
            xl[i] = std::isfinite(lo[i]) ? lo[i] : -2e19;
            xu[i] = std::isfinite(hi[i]) ? hi[i] : 2e19;
        }
        for (int j = 0; j < m; ++j) gl[j] = gu[j] = b[j];
        return true;
    }
    bool get_starting_point(Index, bool, Number* x, bool, Number*, Number*, Index, bool,
                            Number*) override {
        for (int i = 0; i < n; ++i) x[i] = std::clamp(x0[i], lo[i], hi[i]);
        return true;
    }
    bool eval_f(Index, const Number* x, bool, Number& f) override {
        f = 0;
        for (int i = 0; i < n; ++i) f += w[i] * std::pow(std::abs(x[i]), p);
        return true;
    }
    bool eval_grad_f(Index, const Number* x, bool, Number* g) override {
        for (int i = 0; i < n; ++i)
            g[i] = w[i] * p * std::pow(std::abs(x[i]), p - 1.0) * (x[i] < 0 ? -1.0 : 1.0);
        return true;
    }
    bool eval_g(Index, const Number* x, bool, Index, Number* g) override {
        for (int j = 0; j < m; ++j) g[j] = 0;
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < m; ++j) g[j] += A[i * m + j] * x[i];
        return true;
    }
    bool eval_jac_g(Index, const Number*, bool, Index, Index, Index* iRow, Index* jCol,
                    Number* values) override {
        if (values == nullptr) {
            for (int j = 0, k = 0; j < m; ++j)
                for (int i = 0; i < n; ++i, ++k) iRow[k] = j, jCol[k] = i;
        } else {
            for (int j = 0, k = 0; j < m; ++j)
                for (int i = 0; i < n; ++i, ++k) values[k] = A[i * m + j];
        }
        return true;
    }
    bool eval_h(Index, const Number* x, bool, Number sigma, Index, const Number*, bool, Index,
                Index* iRow, Index* jCol, Number* values) override {
        if (values == nullptr) {
            for (int i = 0; i < n; ++i) iRow[i] = jCol[i] = i;
        } else {
            for (int i = 0; i < n; ++i)
                values[i] = sigma * w[i] * p * (p - 1.0) *
                            (p == 2.0 ? 1.0 : std::pow(std::abs(x[i]), p - 2.0));
        }
        return true;
    }
    bool intermediate_callback(Ipopt::AlgorithmMode, Index iter, Number, Number, Number, Number,
                               Number, Number, Number, Number, Index, const Ipopt::IpoptData*,
                               Ipopt::IpoptCalculatedQuantities*) override {
        iterations = iter;
        return true;
    }
    void finalize_solution(Ipopt::SolverReturn status, Index, const Number* x, const Number*,
                           const Number*, Index, const Number*, const Number*, Number,
                           const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
        solverStatus = status;
        for (int i = 0; i < n; ++i) x0[i] = x[i];
    }
};
}  // namespace

struct StaticOptimizationIpopt::Impl {
    Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
    Ipopt::SmartPtr<SOProblem> problem;
    Eigen::MatrixXd A;  // contiguous copy
    Eigen::VectorXd b, w, lo, hi, x;
};

StaticOptimizationIpopt::StaticOptimizationIpopt(int m, int n, IpoptSOSettings s)
    : impl_(std::make_unique<Impl>()), settings_(s), m_(m), n_(n) {
    if (m <= 0 || n <= 0) fail("StaticOptimizationIpopt: need m, n > 0 (m = ", m, ", n = ", n, ")");
    if (!(s.exponent >= 1.0))
        fail("StaticOptimizationIpopt: exponent must be >= 1, found ", s.exponent);
    Impl& d = *impl_;
    d.app = IpoptApplicationFactory();
    auto& o = *d.app->Options();
    o.SetIntegerValue("print_level", 0);
    o.SetStringValue("sb", "yes");
    o.SetNumericValue("tol", s.tolerance);
    o.SetNumericValue("constr_viol_tol", s.constraintTolerance);
    o.SetIntegerValue("max_iter", s.maxIterations);
    o.SetStringValue("jac_c_constant", "yes");
    o.SetStringValue("mu_strategy", "adaptive");
    // Exact bounds and unscaled constraints: the solution is compared with BoundedQP's.
    o.SetStringValue("nlp_scaling_method", "none");
    o.SetNumericValue("bound_relax_factor", 0.0);
    o.SetNumericValue("acceptable_tol", 1e-9);
    o.SetNumericValue("acceptable_constr_viol_tol", 1e-9);
    if (s.exponent == 2.0) o.SetStringValue("hessian_constant", "yes");
    if (s.exponent < 2.0) o.SetStringValue("hessian_approximation", "limited-memory");
    if (d.app->Initialize() != Ipopt::Solve_Succeeded)
        fail("StaticOptimizationIpopt: Ipopt failed to initialize");
    d.problem = new SOProblem();
    d.A.resize(m, n);
    d.b.resize(m);
    d.w.resize(n);
    d.lo.resize(n);
    d.hi.resize(n);
    d.x.resize(n);
}

StaticOptimizationIpopt::~StaticOptimizationIpopt() = default;

IpoptSOResult StaticOptimizationIpopt::solve(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                             const Eigen::Ref<const Eigen::VectorXd>& b,
                                             const Eigen::Ref<const Eigen::VectorXd>& w,
                                             const Eigen::Ref<const Eigen::VectorXd>& lo,
                                             const Eigen::Ref<const Eigen::VectorXd>& hi,
                                             Eigen::Ref<Eigen::VectorXd> x) {
    if (A.rows() != m_ || A.cols() != n_)
        fail("StaticOptimizationIpopt: A has shape (", A.rows(), ", ", A.cols(), "); expected (",
             m_, ", ", n_, ")");
    checkSize("b", b.size(), m_);
    checkSize("w", w.size(), n_);
    checkSize("lo", lo.size(), n_);
    checkSize("hi", hi.size(), n_);
    checkSize("x", x.size(), n_);
    Impl& d = *impl_;
    d.A = A;
    d.b = b;
    d.w = w;
    d.lo = lo;
    d.hi = hi;
    d.x = x;
    SOProblem& P = *d.problem;
    P.A = d.A.data();
    P.b = d.b.data();
    P.w = d.w.data();
    P.lo = d.lo.data();
    P.hi = d.hi.data();
    P.x0 = d.x.data();
    P.m = m_;
    P.n = n_;
    P.p = settings_.exponent;
    P.iterations = 0;
    const Ipopt::ApplicationReturnStatus st = d.app->OptimizeTNLP(d.problem);
    IpoptSOResult r;
    r.ipoptStatus = static_cast<int>(st);
    r.iterations = P.iterations;
    x = d.x;
    r.equalityResidual = (d.A * d.x - d.b).cwiseAbs().maxCoeff();
    for (int i = 0; i < n_; ++i) r.cost += d.w[i] * std::pow(std::abs(d.x[i]), settings_.exponent);
    switch (st) {
        case Ipopt::Solve_Succeeded:
        case Ipopt::Solved_To_Acceptable_Level:
            r.status = IpoptSOResult::Status::Optimal;
            r.message =
                st == Ipopt::Solve_Succeeded ? "solve succeeded" : "solved to acceptable level";
            break;
        case Ipopt::Infeasible_Problem_Detected:
            r.status = IpoptSOResult::Status::Infeasible;
            r.message = "infeasible problem detected";
            break;
        default:
            r.status = IpoptSOResult::Status::Failed;
            r.message = message("Ipopt return status ", static_cast<int>(st));
    }
    return r;
}

}  // namespace neuromech
