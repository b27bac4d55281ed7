#include "neuromech/muscle/thelen2003.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "muscle_numerics.hpp"
#include "neuromech/core/error.hpp"
#include "neuromech/muscle/activation.hpp"
#include "neuromech/muscle/fiber_equilibrium.hpp"

namespace neuromech {
namespace thelen2003 {

namespace {
// Toe region of Thelen's tendon: k_toe = 3, F_toe = 0.33; e_toe and k_lin exact for C1 at the
// toe end and f_T(1 + e0) = 1 (OpenSim's closed form of the paper's rounded e_toe = 0.609 e0).
constexpr double kToe = 3.0;
constexpr double fToe = 0.33;
double toeStrain(double e0) {
    const double e3 = std::exp(3.0);
    return 99.0 * e0 * e3 / (166.0 * e3 - 67.0);
}
double linearStiffness(double e0) { return 0.67 / (e0 - toeStrain(e0)); }
}  // namespace

// Thelen (2003) eq. 4.
double activeForceLength(double l, double kShapeActive) {
    const double x = (l - 1.0) * (l - 1.0);
    return std::exp(-x / kShapeActive);
}
double activeForceLengthDerivative(double l, double kShapeActive) {
    const double d = l - 1.0;
    return -2.0 * d / kShapeActive * std::exp(-d * d / kShapeActive);
}

// Thelen (2003) eq. 3.
double passiveForceLength(double l, double k, double e0) {
    if (!(l > 1.0)) return 0.0;
    return (std::exp(k * (l - 1.0) / e0) - 1.0) / (std::exp(k) - 1.0);
}
double passiveForceLengthDerivative(double l, double k, double e0) {
    if (!(l > 1.0)) return 0.0;
    return k / e0 * std::exp(k * (l - 1.0) / e0) / (std::exp(k) - 1.0);
}

// Thelen (2003) eq. 5.
double tendonForceLength(double lt, double e0) {
    const double e = lt - 1.0;
    const double eToe = toeStrain(e0);
    if (e > eToe) return linearStiffness(e0) * (e - eToe) + fToe;
    if (e > 0.0) return fToe / (std::exp(kToe) - 1.0) * (std::exp(kToe * e / eToe) - 1.0);
    return 0.0;
}
double tendonForceLengthDerivative(double lt, double e0) {
    const double e = lt - 1.0;
    const double eToe = toeStrain(e0);
    if (e > eToe) return linearStiffness(e0);
    if (e > 0.0) return fToe / (std::exp(kToe) - 1.0) * (kToe / eToe) * std::exp(kToe * e / eToe);
    return 0.0;
}

namespace {
// b of Thelen eq. 7 and db/dF at active force F (afl = a f_L).
void thelenB(double afl, double F, double af, double flen, double& b, double& db) {
    if (F <= afl) {  // shortening
        b = afl + F / af;
        db = 1.0 / af;
    } else {  // lengthening
        b = (2.0 + 2.0 / af) * (afl * flen - F) / (flen - 1.0);
        db = (2.0 + 2.0 / af) * (-1.0) / (flen - 1.0);
    }
}
}  // namespace

// Thelen (2003) eqs. 6-7, with OpenSim's linear extrapolation beyond F = 0 and F = thr a f_L Flen.
double normFiberVelocity(double a, double fal, double F, double af, double flen, double thr) {
    const double afl = a * fal;
    const double scale = 0.25 + 0.75 * a;
    const double asymptoteE = afl * flen;
    double b = 0, db = 0;
    if (F > 0.0 && F < asymptoteE * thr) {
        thelenB(afl, F, af, flen, b, db);
        return scale * (F - afl) / b;
    }
    const double F0 = (F <= 0.0) ? 0.0 : thr * asymptoteE;
    thelenB(afl, F0, af, flen, b, db);
    const double v0 = scale * (F0 - afl) / b;
    const double slope = scale / b - scale * (F0 - afl) / (b * b) * db;
    return v0 + slope * (F - F0);
}

double normFiberVelocityDerivative(double a, double fal, double F, double af, double flen,
                                   double thr) {
    const double afl = a * fal;
    const double scale = 0.25 + 0.75 * a;
    const double asymptoteE = afl * flen;
    double b = 0, db = 0;
    double Fe = F;
    if (!(F > 0.0 && F < asymptoteE * thr)) Fe = (F <= 0.0) ? 0.0 : thr * asymptoteE;
    thelenB(afl, Fe, af, flen, b, db);
    return scale / b - scale * (Fe - afl) / (b * b) * db;
}

double forceVelocityMultiplier(double a, double fal, double v, double af, double flen, double thr,
                               double tolerance, int maxIterations) {
    double err = 1.0;
    int iter = 0;
    double F = a * fal;  // f_V = 1
    while (std::abs(err) >= tolerance && iter < maxIterations) {
        err = normFiberVelocity(a, fal, F, af, flen, thr) - v;
        const double d = normFiberVelocityDerivative(a, fal, F, af, flen, thr);
        if (std::abs(d) > numerics::kSignificantReal) F -= err / d;
        ++iter;
    }
    if (!(std::abs(err) < tolerance))
        throw std::runtime_error("the force-velocity multiplier did not converge");
    return std::max(0.0, F / (a * fal));
}

// Thelen (2003) eqs. 6-7 inverted piece by piece (see the header); the extrapolations are the
// lines of normFiberVelocity through (F0, v(F0)) with slope v'(F0), F0 = 0 or thr a f_L Flen.
double forceVelocityMultiplierClosedForm(double a, double fal, double v, double af, double flen,
                                         double thr) {
    const double afl = a * fal;
    const double scale = 0.25 + 0.75 * a;
    double F = 0.0;
    if (v <= -scale) {
        // Below F = 0 (v(0) = -s): slope s / afl + s / (afl Af), from eq. 7's shortening b.
        F = (v + scale) / (scale / afl + scale / (afl * af));
    } else if (v <= 0.0) {
        F = afl * (scale + v) / (scale - v / af);  // shortening: v (afl + F/Af) = s (F - afl)
    } else {
        const double k = (2.0 + 2.0 / af) / (flen - 1.0);  // lengthening b = k (afl Flen - F)
        const double F0 = thr * afl * flen;
        const double b0 = k * (afl * flen - F0);
        const double v0 = scale * (F0 - afl) / b0;
        if (v < v0)
            F = afl * (scale + k * flen * v) / (scale + k * v);
        else
            F = F0 + (v - v0) / (scale / b0 + scale * (F0 - afl) / (b0 * b0) * k);
    }
    return std::max(0.0, F / afl);
}

}  // namespace thelen2003

using namespace thelen2003;

Thelen2003Muscle::Thelen2003Muscle(const MuscleSpec& s) : spec_(s) {
    const std::string who = message("Thelen2003Muscle '", s.name, "': ");
    auto require = [&](bool ok, const char* prop, const char* what, double v) {
        if (!ok) fail(who, prop, " ", what, ", found ", v);
    };
    require(s.fMaxTendonStrain > 0, "FmaxTendonStrain", "must be > 0", s.fMaxTendonStrain);
    require(s.fMaxMuscleStrain > 0, "FmaxMuscleStrain", "must be > 0", s.fMaxMuscleStrain);
    require(s.kShapeActive > 0, "KshapeActive", "must be > 0", s.kShapeActive);
    require(s.kShapePassive > 0, "KshapePassive", "must be > 0", s.kShapePassive);
    require(s.af > 0, "Af", "must be > 0", s.af);
    require(s.flen > 1.0, "Flen", "must be > 1", s.flen);
    require(s.fvLinearExtrapThreshold > 1.0 / s.flen, "fv_linear_extrap_threshold",
            "must be > 1/Flen", s.fvLinearExtrapThreshold);
    require(s.minimumActivation >= 0.01, "minimum_activation",
            "must be >= 0.01 (OpenSim 4.x; the force-velocity inverse is singular at a = 0)",
            s.minimumActivation);
    require(s.minimumActivation < 1.0, "minimum_activation", "must be < 1", s.minimumActivation);
    require(s.activationTimeConstant >= numerics::kSignificantReal, "activation_time_constant",
            "must be > 0", s.activationTimeConstant);
    require(s.deactivationTimeConstant >= numerics::kSignificantReal, "deactivation_time_constant",
            "must be > 0", s.deactivationTimeConstant);
    try {
        pennation_ = FixedWidthPennation(s.optimalFiberLength, s.pennationAngleAtOptimal,
                                         s.maximumPennationAngle);
    } catch (const std::invalid_argument& e) {
        fail(who, e.what());
    }
}

double Thelen2003Muscle::fal(double l) const { return activeForceLength(l, spec_.kShapeActive); }
double Thelen2003Muscle::fpe(double l) const {
    return passiveForceLength(l, spec_.kShapePassive, spec_.fMaxMuscleStrain);
}
double Thelen2003Muscle::fse(double l) const {
    return tendonForceLength(l, spec_.fMaxTendonStrain);
}

double Thelen2003Muscle::activationDerivative(double u, double a) const {
    // ignore_activation_dynamics (an extension: OpenSim's Thelen2003Muscle rejects it): the
    // activation is the excitation, no state.
    if (spec_.ignoreActivationDynamics) return 0.0;
    return firstOrderActivationDerivative(u, a, spec_.activationTimeConstant,
                                          spec_.deactivationTimeConstant, spec_.minimumActivation);
}

MuscleState Thelen2003Muscle::state(double activation, double lMT, double vMT,
                                    double fiberLength) const {
    if (spec_.ignoreTendonCompliance) return rigidState(activation, lMT, vMT);
    const MuscleSpec& s = spec_;
    const FixedWidthPennation& pm = pennation_;
    const double fiso = s.maxIsometricForce, ofl = s.optimalFiberLength;
    MuscleState m;
    m.activation = clampActivation(activation, s.minimumActivation);
    const double a = m.activation;
    // Length level (calcMuscleLengthInfo).
    m.fiberLength = std::max(pm.minFiberLength, fiberLength);
    m.normFiberLength = m.fiberLength / ofl;
    m.pennationAngle = pm.pennationAngle(m.fiberLength);
    const double cosphi = std::cos(m.pennationAngle), sinphi = std::sin(m.pennationAngle);
    m.fiberLengthAlongTendon = m.fiberLength * cosphi;
    m.tendonLength = lMT - m.fiberLength * cosphi;
    m.normTendonLength = m.tendonLength / s.tendonSlackLength;
    m.passiveForceMultiplier = fpe(m.normFiberLength);
    m.activeForceLengthMultiplier = fal(m.normFiberLength);
    // Velocity level (calcFiberVelocityInfo): f_V from the force balance, v from Thelen's relation.
    const double ft = fse(m.normTendonLength);
    const double afalfv = ft / cosphi - m.passiveForceMultiplier;
    double fv = afalfv / (a * m.activeForceLengthMultiplier);
    double vN = normFiberVelocity(a, m.activeForceLengthMultiplier, afalfv, s.af, s.flen,
                                  s.fvLinearExtrapThreshold);
    double v = vN * s.maxContractionVelocity * ofl;
    double dphi = pm.pennationAngularVelocity(std::tan(m.pennationAngle), m.fiberLength, v);
    double vAT = v * cosphi - m.fiberLength * sinphi * dphi;
    double vT = vMT - v * cosphi + m.fiberLength * sinphi * dphi;
    if (fiberLength <= pm.minFiberLength && vN <= 0) {  // isFiberStateClamped
        v = vAT = vN = dphi = 0;
        vT = vMT;
        fv = 1.0;
        m.fiberClamped = true;
    }
    m.fiberVelocity = v;
    m.normFiberVelocity = vN;
    m.fiberVelocityAlongTendon = vAT;
    m.pennationAngularVelocity = dphi;
    m.tendonVelocity = vT;
    m.forceVelocityMultiplier = fv;
    // Dynamics level (calcMuscleDynamicsInfo).
    if (!m.fiberClamped) {
        m.activeFiberForce = a * m.activeForceLengthMultiplier * fv * fiso;
        m.fiberForce = (a * m.activeForceLengthMultiplier * fv + m.passiveForceMultiplier) * fiso;
    }
    m.passiveFiberForce = m.passiveForceMultiplier * fiso;
    m.fiberForceAlongTendon = m.fiberForce * cosphi;
    m.normTendonForce = ft;
    m.tendonForce = ft * fiso;
    return m;
}

MuscleState Thelen2003Muscle::rigidState(double activation, double lMT, double vMT) const {
    const MuscleSpec& s = spec_;
    const FixedWidthPennation& pm = pennation_;
    const double fiso = s.maxIsometricForce, ofl = s.optimalFiberLength;
    MuscleState m;
    m.activation = clampActivation(activation, s.minimumActivation);
    const double a = m.activation;
    m.fiberLength = std::max(pm.minFiberLength, pm.fiberLength(lMT, s.tendonSlackLength));
    m.normFiberLength = m.fiberLength / ofl;
    m.pennationAngle = pm.pennationAngle(m.fiberLength);
    const double cosphi = std::cos(m.pennationAngle), sinphi = std::sin(m.pennationAngle);
    m.fiberLengthAlongTendon = m.fiberLength * cosphi;
    m.tendonLength = lMT - m.fiberLengthAlongTendon;
    m.normTendonLength = m.tendonLength / s.tendonSlackLength;
    m.passiveForceMultiplier = fpe(m.normFiberLength);
    m.activeForceLengthMultiplier = fal(m.normFiberLength);
    const double v = vMT * cosphi;
    const double vN = v / (s.maxContractionVelocity * ofl);
    const double dphi = pm.pennationAngularVelocity(std::tan(m.pennationAngle), m.fiberLength, v);
    m.fiberVelocity = v;
    m.normFiberVelocity = vN;
    m.fiberVelocityAlongTendon = v * cosphi - m.fiberLength * sinphi * dphi;
    m.pennationAngularVelocity = dphi;
    m.tendonVelocity = 0.0;
    if (m.fiberLength <= pm.minFiberLength && vN <= 0) {
        m.fiberClamped = true;
        m.forceVelocityMultiplier = 1.0;
        m.fiberVelocity = m.normFiberVelocity = m.fiberVelocityAlongTendon =
            m.pennationAngularVelocity = 0;
    } else {
        // The exact root of Thelen's relation (equals Newton to 1e-13 to 1e-12; 92 Newton
        // solves were a third of the muscle-driven rigid-tendon derivative).
        m.forceVelocityMultiplier = forceVelocityMultiplierClosedForm(
            a, m.activeForceLengthMultiplier, vN, s.af, s.flen, s.fvLinearExtrapThreshold);
        m.activeFiberForce = a * m.activeForceLengthMultiplier * m.forceVelocityMultiplier * fiso;
        m.fiberForce = m.activeFiberForce + m.passiveForceMultiplier * fiso;
    }
    m.passiveFiberForce = m.passiveForceMultiplier * fiso;
    m.fiberForceAlongTendon = m.fiberForce * cosphi;
    m.tendonForce = m.fiberForceAlongTendon;
    m.normTendonForce = m.tendonForce / fiso;
    return m;
}

// OpenSim's Thelen2003Muscle::initMuscleState, step for step (the result depends on the
// iteration: the force-velocity multiplier is refreshed from a stiffness-based guess of the
// fiber velocity between Newton steps, each to a loose tolerance).
EquilibriumResult Thelen2003Muscle::equilibrium(double activation, double lMT, double vMT) const {
    EquilibriumResult r;
    if (spec_.ignoreTendonCompliance) {
        r.status = EquilibriumStatus::RigidTendon;
        r.iterations = 0;
        r.residual = 0.0;
        try {
            r.state = rigidState(activation, lMT, vMT);
        } catch (const std::exception& e) {
            r.status = EquilibriumStatus::Failed;
            r.message = e.what();
            r.state = numerics::nanState();
        }
        return r;
    }
    const MuscleSpec& s = spec_;
    const FixedWidthPennation& pm = pennation_;
    const double ma = clampActivation(activation, s.minimumActivation);
    const double ml = lMT, dml = vMT;
    const double tsl = s.tendonSlackLength, ofl = s.optimalFiberLength;
    const double vol = pm.height;
    const double fiso = s.maxIsometricForce, vmax = s.maxContractionVelocity;
    const double tol = std::max(1e-8 * fiso, numerics::kSignificantReal * 10);
    const int maxIter = 20;
    const double minFL = pm.minFiberLength;

    double fse_ = 0, fal_ = 0, fpe_ = 0, fv = 0;
    double tl = tsl * 1.01;
    double lce = pm.fiberLength(ml, tl);
    double phi = 0, cosphi = 1, tlN = tl / tsl, lceN = lce / ofl;
    double dtl = 0, dlce = 0, dlceN = 0;
    double Fm = 0, FmAT = 0, Ft = 0, ferr = std::numeric_limits<double>::max();
    double dFm_dlce = 0, dFmAT_dlce = 0, dFmAT_dlceAT = 0, dFt_d_lce = 0, dFt_d_tl = 0;

    auto position = [&] {
        phi = pm.pennationAngle(lce);
        cosphi = std::cos(phi);
        tl = ml - lce * cosphi;
        lceN = lce / ofl;
        tlN = tl / tsl;
    };
    auto multipliers = [&] {
        fse_ = fse(tlN);
        fal_ = fal(lceN);
        fpe_ = fpe(lceN);
    };
    auto forceError = [&] {
        Fm = (ma * fal_ * fv + fpe_) * fiso;
        FmAT = Fm * cosphi;
        Ft = fse_ * fiso;
        ferr = FmAT - Ft;
    };
    auto partials = [&] {
        const double dfal = activeForceLengthDerivative(lceN, s.kShapeActive);
        const double dfpe = passiveForceLengthDerivative(lceN, s.kShapePassive, s.fMaxMuscleStrain);
        dFm_dlce = ((ma * fv) * dfal + dfpe) * fiso * (1 / ofl);
        // d(F_m cos phi)/d l_M with cos phi = sqrt(1 - h^2/l^2) (constant thickness).
        const double h2 = vol * vol, l2 = lce * lce, l3 = l2 * lce;
        const double dcosphi = h2 / (l3 * std::pow(1 - h2 / l2, 0.5));
        dFmAT_dlce = dFm_dlce * cosphi + Fm * dcosphi;
        dFmAT_dlceAT = dFmAT_dlce * cosphi;
        const double dfse = tendonForceLengthDerivative(tl / tsl, s.fMaxTendonStrain);
        dFt_d_tl = dfse * (fiso / tsl);
        const double hl = vol / lce;
        const double dphi = -vol / (lce * lce * std::pow(1 - hl * hl, 0.5));
        const double dtl_dlce = -std::cos(phi) + lce * std::sin(phi) * dphi;
        dFt_d_lce = tendonForceLengthDerivative(tlN, s.fMaxTendonStrain) * dtl_dlce * (fiso / tsl);
    };
    auto velocity = [&] {
        // Share the MTU speed between tendon and fiber by their (series) stiffnesses.
        if (std::abs(dFmAT_dlceAT + dFt_d_tl) > numerics::kSignificantReal && tl > tsl)
            dtl = (dFmAT_dlceAT / (dFmAT_dlceAT + dFt_d_tl)) * dml;
        else
            dtl = dml;
        dlce = (dml - dtl) * cosphi;
        dlceN = dlce / (vmax * ofl);
        fv = forceVelocityMultiplier(ma, fal_, dlceN, s.af, s.flen, s.fvLinearExtrapThreshold, tol,
                                     100);
    };

    auto initialVelocity = [&] { fv = 1.0; };
    r = solveFiberEquilibrium(
        {lce, ferr, dFmAT_dlce, dFt_d_lce},
        {position, multipliers, initialVelocity, forceError, partials, velocity},
        {"Thelen2003Muscle", s.name, tol, maxIter, minFL, ma});
    if (r.status == EquilibriumStatus::Failed) return r;
    r.fiberStateValue = lce;
    r.state = state(activation, lMT, vMT, lce);
    return r;
}

}  // namespace neuromech
