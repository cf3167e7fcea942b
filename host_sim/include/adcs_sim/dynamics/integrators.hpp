// Ordinary differential equation integrators of the simulator: fixed-step
// classical Runge-Kutta (RK4), the adaptive embedded Dormand-Prince 5(4)
// pair with FSAL, error control and a 4th-order dense output, and the
// Dormand-Prince 8(5,3) pair (DOP853) without dense output.
//
// Generic over the state type: any Eigen column vector (fixed or dynamic
// size) of double. The derivative is any callable
//     State f(double t, const State &x)
// returning dx/dt. Time t is whatever the caller integrates in (the
// propagator uses seconds since its epoch).
//
// References:
//   Dormand, J.R. & Prince, P.J. (1980), "A family of embedded Runge-Kutta
//     formulae", J. Comp. Appl. Math. 6(1), 19-26 (the RK5(4)7M tableau).
//   Hairer, E., Norsett, S.P. & Wanner, G. (1993), Solving Ordinary
//     Differential Equations I, 2nd ed., Springer: sec. II.4 (step-size
//     control, eq. 4.10-4.13), sec. II.6 (dense output of DOPRI5).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace adcs::sim
{

// One classical Runge-Kutta step of size h from (t, x) (Hairer et al. 1993,
// table II.1.2 left, "the" RK4). Fourth order: halving h divides the global
// error by ~16.
template <class State, class Deriv> State rk4_step(Deriv &&f, double t, const State &x, double h)
{
    const State k1 = f(t, x);
    const State k2 = f(t + 0.5 * h, State(x + (0.5 * h) * k1));
    const State k3 = f(t + 0.5 * h, State(x + (0.5 * h) * k2));
    const State k4 = f(t + h, State(x + h * k3));
    return State(x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4));
}

// Integrate from t0 to t1 with fixed-size RK4 steps of at most h (the last
// step is shortened so that t1 is hit exactly). Throws std::invalid_argument
// if h <= 0 or is not finite.
template <class State, class Deriv>
State rk4_integrate(Deriv &&f, double t0, const State &x0, double t1, double h)
{
    if (!(h > 0.0) || !std::isfinite(h)) {
        throw std::invalid_argument("rk4_integrate: step size must be positive and finite");
    }
    State x = x0;
    double t = t0;
    const double dir = t1 >= t0 ? 1.0 : -1.0;
    while (dir * (t1 - t) > 0.0) {
        double step = dir * std::min(h, std::abs(t1 - t));
        x = rk4_step(f, t, x, step);
        // Land exactly on t1 when the remaining interval is one rounding off.
        t = (std::abs(t1 - (t + step)) <= 1e-12 * std::max(1.0, std::abs(t1))) ? t1 : t + step;
    }
    return x;
}

// Settings of the adaptive integrator. The local error estimate err of each
// step is accepted when
//     sqrt( mean_i ( err_i / (abs_tol + rel_tol * max(|x0_i|, |x1_i|)) )^2 ) <= 1
// (Hairer et al. 1993, eq. II.4.11), and the next step is
//     h_new = h * clamp(safety * norm^(-1/5), min_factor, max_factor)
// (eq. II.4.13; after a rejected step the growth is capped at 1).
struct AdaptiveOptions {
    double abs_tol = 1e-9;     // [state units] absolute tolerance per component
    double rel_tol = 1e-9;     // [-] relative tolerance per component
    double initial_step = 0.0; // [t units] first trial step; 0 = chosen automatically
    double min_step = 0.0;     // [t units] |h| below this throws (never below 16 ulp of t)
    double max_step = std::numeric_limits<double>::infinity(); // [t units] cap on |h|
    double safety = 0.9;     // [-] safety factor of the controller
    double min_factor = 0.2; // [-] smallest step ratio h_new / h
    double max_factor = 5.0; // [-] largest step ratio h_new / h
    long max_steps =
        10000000; // integrate(): accepted steps; step_to_limit(): attempts per call (throws beyond)
};

// Counters of one adaptive integration.
struct AdaptiveStats {
    long accepted = 0;    // accepted steps
    long rejected = 0;    // rejected steps
    long evaluations = 0; // derivative evaluations
};

// Integrate with an adaptive stepper (DormandPrince54, DormandPrince853) from
// t0 to t1 (either direction) and return x(t1): reset, then accepted steps
// until t1 is reached exactly. Throws std::runtime_error, naming `who`, after
// options().max_steps steps.
template <class Stepper, class State, class Deriv>
State integrate_adaptive(Stepper &stepper, Deriv &&f, double t0, const State &x0, double t1,
                         const char *who)
{
    stepper.reset(f, t0, x0);
    long steps = 0;
    while (stepper.time() != t1) {
        if (++steps > stepper.options().max_steps) {
            std::ostringstream msg;
            msg << who << ": more than " << stepper.options().max_steps
                << " steps (t = " << stepper.time() << ")";
            throw std::runtime_error(msg.str());
        }
        stepper.step_to_limit(f, t1);
    }
    return stepper.state();
}

// One accepted step of an embedded Runge-Kutta pair towards t_limit, with the
// step-size controller DormandPrince54 and DormandPrince853 share (Hairer et
// al. 1993, sec. II.4; formula at the top of this file). attempt(h) returns
// the weighted error norm of a trial step of size h (non-finite counts as a
// rejection); commit(h, t_new) accepts that trial. h_stored is the
// controller's step magnitude carried between calls; exponent is -1/(q+1) for
// the pair's lower order q. A step shortened to land on t_limit leaves the
// controller's larger step stored for the next call. Returns the new time.
// Throws std::runtime_error, naming `who`, after opt.max_steps rejected
// attempts or when the step falls below the floor before reaching t_limit.
template <class Attempt, class Commit>
double adaptive_step(const char *who, const AdaptiveOptions &opt, AdaptiveStats &stats, double t,
                     double t_limit, double &h_stored, double exponent, Attempt &&attempt,
                     Commit &&commit)
{
    const double dir = t_limit > t ? 1.0 : -1.0;
    double h = dir * std::min(std::abs(h_stored), opt.max_step);
    bool last_rejected = false;
    long attempts = 0;
    for (;;) {
        if (++attempts > opt.max_steps) {
            std::ostringstream msg;
            msg << who << ": more than " << opt.max_steps << " rejected attempts at t = " << t;
            throw std::runtime_error(msg.str());
        }
        bool lands = false;
        if (std::abs(h) >= std::abs(t_limit - t)) {
            h = t_limit - t;
            lands = true;
        }
        const double h_floor =
            std::max(opt.min_step,
                     16.0 * std::numeric_limits<double>::epsilon() * std::max(1.0, std::abs(t)));
        if (std::abs(h) < h_floor && !lands) {
            std::ostringstream msg;
            msg.precision(17);
            msg << who << ": step size underflow at t = " << t << " (|h| = " << std::abs(h)
                << " < minimum " << h_floor << "); tolerances abs " << opt.abs_tol << ", rel "
                << opt.rel_tol << " cannot be met";
            throw std::runtime_error(msg.str());
        }
        const double err = attempt(h);
        if (std::isfinite(err) && err <= 1.0) {
            const double t_new = lands ? t_limit : t + h;
            commit(h, t_new);
            ++stats.accepted;
            double factor = err == 0.0 ? opt.max_factor : opt.safety * std::pow(err, exponent);
            factor = std::clamp(factor, opt.min_factor, last_rejected ? 1.0 : opt.max_factor);
            const double h_next = std::abs(h) * factor;
            h_stored = (lands && !last_rejected) ? std::max(std::abs(h_stored), h_next) : h_next;
            return t_new;
        }
        // A rejected or non-finite trial (e.g. overflow): shrink and retry.
        ++stats.rejected;
        const double factor = std::isfinite(err)
                                  ? std::max(opt.min_factor, opt.safety * std::pow(err, exponent))
                                  : opt.min_factor;
        h *= std::min(1.0, factor);
        last_rejected = true;
    }
}

// Dormand-Prince 5(4) stepper (RK5(4)7M, Dormand & Prince 1980, table 2).
// The solution is propagated with the 5th-order weights (local
// extrapolation); the 4th-order embedded solution only estimates the error.
// FSAL: the 7th stage of an accepted step is the 1st stage of the next.
//
// Use either integrate() (t0 -> t1 in one call), or reset() followed by
// step_to_limit() calls, which advance one accepted step at a time and offer
// dense output (interpolate()) anywhere inside the last accepted step.
template <class State> class DormandPrince54
{
  public:
    explicit DormandPrince54(const AdaptiveOptions &options = AdaptiveOptions{}) : opt_(options)
    {
        validate_options(opt_);
    }

    const AdaptiveOptions &options() const { return opt_; }
    const AdaptiveStats &stats() const { return stats_; }

    // Start a new integration at (t0, x0). The next step tries h_trial if it
    // is non-zero, else options().initial_step, else an automatic guess.
    template <class Deriv> void reset(Deriv &&f, double t0, const State &x0)
    {
        t_ = t0;
        x_ = x0;
        k1_ = f(t_, x_);
        ++stats_.evaluations;
        have_k1_ = true;
        h_ = opt_.initial_step;
        step_valid_ = false;
    }

    double time() const { return t_; }
    const State &state() const { return x_; }
    // Derivative at the current point (the FSAL stage).
    const State &derivative() const { return k1_; }

    // Take one accepted step towards t_limit without passing it (the step is
    // shortened to land on t_limit exactly). Returns the new time. Throws
    // std::runtime_error if the step size underflows options().min_step or
    // max_steps attempts are exceeded, naming the time and step size.
    template <class Deriv> double step_to_limit(Deriv &&f, double t_limit)
    {
        if (!have_k1_) {
            throw std::logic_error("DormandPrince54: reset() must be called before stepping");
        }
        const double span = t_limit - t_;
        if (span == 0.0) {
            return t_;
        }
        const double dir = span > 0.0 ? 1.0 : -1.0;
        if (h_ == 0.0) {
            h_ = initial_step_guess(f, dir);
        }
        return adaptive_step(
            "DormandPrince54", opt_, stats_, t_, t_limit, h_, -0.2,
            [&](double h) { return attempt(f, h); },
            [&](double h, double t_new) {
                // Commit the trial and prepare the dense output.
                t_prev_ = t_;
                h_prev_ = h;
                x_ = x_new_;
                t_ = t_new;
                k1_ = k7_; // FSAL
                step_valid_ = true;
            });
    }

    // Dense output at t inside the last accepted step [t_prev, t], 4th order
    // (Hairer et al. 1993, sec. II.6, the continuous extension of DOPRI5 by
    // Dormand & Prince 1986, coefficients as in Hairer's DOPRI5). Throws
    // std::logic_error if no step has been accepted yet or t is outside it.
    State interpolate(double t) const
    {
        if (!step_valid_) {
            throw std::logic_error("DormandPrince54::interpolate: no accepted step yet");
        }
        const double lo = std::min(t_prev_, t_), hi = std::max(t_prev_, t_);
        const double slack = 1e-12 * std::max(1.0, std::abs(hi));
        if (t < lo - slack || t > hi + slack) {
            std::ostringstream msg;
            msg.precision(17);
            msg << "DormandPrince54::interpolate: t = " << t << " outside the last step [" << lo
                << ", " << hi << "]";
            throw std::logic_error(msg.str());
        }
        const double theta = (t - t_prev_) / h_prev_;
        const double theta1 = 1.0 - theta;
        return State(r1_ + theta * (r2_ + theta1 * (r3_ + theta * (r4_ + theta1 * r5_))));
    }

    // Integrate from t0 to t1 (either direction) and return x(t1).
    template <class Deriv> State integrate(Deriv &&f, double t0, const State &x0, double t1)
    {
        return integrate_adaptive(*this, f, t0, x0, t1, "DormandPrince54::integrate");
    }

  private:
    static void validate_options(const AdaptiveOptions &o)
    {
        auto bad = [](const char *what) {
            throw std::invalid_argument(std::string("DormandPrince54: invalid option ") + what);
        };
        if (!(o.abs_tol >= 0.0) || !(o.rel_tol >= 0.0) || (o.abs_tol == 0.0 && o.rel_tol == 0.0)) {
            bad("abs_tol/rel_tol (need >= 0, not both zero)");
        }
        if (!(o.safety > 0.0 && o.safety <= 1.0))
            bad("safety (need 0 < safety <= 1)");
        if (!(o.min_factor > 0.0 && o.min_factor < 1.0))
            bad("min_factor (need 0 < min_factor < 1)");
        if (!(o.max_factor > 1.0))
            bad("max_factor (need > 1)");
        if (!(o.max_step > 0.0))
            bad("max_step (need > 0)");
        if (!(o.min_step >= 0.0))
            bad("min_step (need >= 0)");
        if (!(o.initial_step >= 0.0) || !std::isfinite(o.initial_step))
            bad("initial_step (need >= 0)");
        if (o.max_steps <= 0)
            bad("max_steps (need > 0)");
    }

    // Weighted RMS norm of an error vector (Hairer et al. 1993, eq. II.4.11).
    double error_norm(const State &err, const State &x0, const State &x1) const
    {
        const auto scale = opt_.abs_tol + opt_.rel_tol * x0.array().abs().max(x1.array().abs());
        const double n = static_cast<double>(err.size());
        return std::sqrt((err.array() / scale).square().sum() / n);
    }

    // Starting step (Hairer et al. 1993, sec. II.4, "automatic step size
    // selection", steps a-f).
    template <class Deriv> double initial_step_guess(Deriv &&f, double dir)
    {
        const auto scale = opt_.abs_tol + opt_.rel_tol * x_.array().abs();
        const double n = static_cast<double>(x_.size());
        const double d0 = std::sqrt((x_.array() / scale).square().sum() / n);
        const double d1 = std::sqrt((k1_.array() / scale).square().sum() / n);
        double h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
        h0 = std::min(h0, opt_.max_step);
        const State x1 = x_ + (dir * h0) * k1_;
        const State f1 = f(t_ + dir * h0, x1);
        ++stats_.evaluations;
        const double d2 = std::sqrt(((f1 - k1_).array() / scale).square().sum() / n) / h0;
        const double dmax = std::max(d1, d2);
        const double h1 = dmax <= 1e-15 ? std::max(1e-6, h0 * 1e-3) : std::pow(0.01 / dmax, 0.2);
        return std::min({100.0 * h0, h1, opt_.max_step});
    }

    // One trial step of size h from (t_, x_); fills x_new_, k7_ and the
    // dense-output coefficients; returns the error norm.
    template <class Deriv> double attempt(Deriv &&f, double h)
    {
        // Dormand & Prince (1980), RK5(4)7M coefficients.
        constexpr double c2 = 1.0 / 5.0, c3 = 3.0 / 10.0, c4 = 4.0 / 5.0, c5 = 8.0 / 9.0;
        constexpr double a21 = 1.0 / 5.0;
        constexpr double a31 = 3.0 / 40.0, a32 = 9.0 / 40.0;
        constexpr double a41 = 44.0 / 45.0, a42 = -56.0 / 15.0, a43 = 32.0 / 9.0;
        constexpr double a51 = 19372.0 / 6561.0, a52 = -25360.0 / 2187.0, a53 = 64448.0 / 6561.0,
                         a54 = -212.0 / 729.0;
        constexpr double a61 = 9017.0 / 3168.0, a62 = -355.0 / 33.0, a63 = 46732.0 / 5247.0,
                         a64 = 49.0 / 176.0, a65 = -5103.0 / 18656.0;
        constexpr double b1 = 35.0 / 384.0, b3 = 500.0 / 1113.0, b4 = 125.0 / 192.0,
                         b5 = -2187.0 / 6784.0, b6 = 11.0 / 84.0;
        // e = b(5th) - b*(4th), b* = (5179/57600, 0, 7571/16695, 393/640,
        // -92097/339200, 187/2100, 1/40).
        constexpr double e1 = 71.0 / 57600.0, e3 = -71.0 / 16695.0, e4 = 71.0 / 1920.0,
                         e5 = -17253.0 / 339200.0, e6 = 22.0 / 525.0, e7 = -1.0 / 40.0;
        // Dense output (Hairer's DOPRI5, contd5).
        constexpr double d1 = -12715105075.0 / 11282082432.0, d3 = 87487479700.0 / 32700410799.0,
                         d4 = -10690763975.0 / 1880347072.0, d5 = 701980252875.0 / 199316789632.0,
                         d6 = -1453857185.0 / 822651844.0, d7 = 69997945.0 / 29380423.0;

        const State &k1 = k1_;
        const State k2 = f(t_ + c2 * h, State(x_ + h * (a21 * k1)));
        const State k3 = f(t_ + c3 * h, State(x_ + h * (a31 * k1 + a32 * k2)));
        const State k4 = f(t_ + c4 * h, State(x_ + h * (a41 * k1 + a42 * k2 + a43 * k3)));
        const State k5 =
            f(t_ + c5 * h, State(x_ + h * (a51 * k1 + a52 * k2 + a53 * k3 + a54 * k4)));
        const State k6 =
            f(t_ + h, State(x_ + h * (a61 * k1 + a62 * k2 + a63 * k3 + a64 * k4 + a65 * k5)));
        x_new_ = x_ + h * (b1 * k1 + b3 * k3 + b4 * k4 + b5 * k5 + b6 * k6);
        k7_ = f(t_ + h, x_new_);
        stats_.evaluations += 6;
        const State err = h * (e1 * k1 + e3 * k3 + e4 * k4 + e5 * k5 + e6 * k6 + e7 * k7_);
        const double norm = error_norm(err, x_, x_new_);
        if (norm <= 1.0) {
            r1_ = x_;
            r2_ = x_new_ - x_;
            r3_ = h * k1 - r2_;
            r4_ = r2_ - h * k7_ - r3_;
            r5_ = h * (d1 * k1 + d3 * k3 + d4 * k4 + d5 * k5 + d6 * k6 + d7 * k7_);
        }
        return norm;
    }

    AdaptiveOptions opt_;
    AdaptiveStats stats_;
    double t_ = 0.0, h_ = 0.0;
    State x_, k1_, x_new_, k7_;
    bool have_k1_ = false;
    // Last accepted step, for dense output.
    bool step_valid_ = false;
    double t_prev_ = 0.0, h_prev_ = 0.0;
    State r1_, r2_, r3_, r4_, r5_;
};

// Dormand-Prince 8(5,3) ("DOP853", Hairer et al. 1993, sec. II.10 and the
// authors' DOP853 code; coefficients of Dormand & Prince's RK8(7)13M as
// published there): 12 stages plus FSAL, the 8th-order solution propagated,
// the local error estimated from the combined 5th- and 3rd-order embedded
// solutions, err = |h| E5^2 / sqrt(n (E5^2 + 0.01 E3^2)) with the weighted
// norms E5, E3 of AdaptiveOptions, and the step controller of
// DormandPrince54 with exponent 1/8. No dense output. Same interface and
// errors as DormandPrince54 (reset, step_to_limit, integrate).
template <class State> class DormandPrince853
{
  public:
    explicit DormandPrince853(const AdaptiveOptions &options = AdaptiveOptions{}) : opt_(options)
    {
        // Reuse the option checks of the 5(4) pair.
        DormandPrince54<State> check(options);
        (void)check;
    }
    const AdaptiveOptions &options() const { return opt_; }
    const AdaptiveStats &stats() const { return stats_; }
    double time() const { return t_; }
    const State &state() const { return x_; }

    template <class Deriv> void reset(Deriv &&f, double t0, const State &x0)
    {
        t_ = t0;
        x_ = x0;
        k1_ = f(t_, x_);
        ++stats_.evaluations;
        have_k1_ = true;
        h_ = opt_.initial_step;
    }

    template <class Deriv> double step_to_limit(Deriv &&f, double t_limit)
    {
        if (!have_k1_) {
            throw std::logic_error("DormandPrince853: reset() must be called before stepping");
        }
        const double span = t_limit - t_;
        if (span == 0.0) {
            return t_;
        }
        const double dir = span > 0.0 ? 1.0 : -1.0;
        if (h_ == 0.0) {
            // Hairer et al. 1993, sec. II.4 starting step for order 8.
            const auto scale = opt_.abs_tol + opt_.rel_tol * x_.array().abs();
            const double n = static_cast<double>(x_.size());
            const double d0 = std::sqrt((x_.array() / scale).square().sum() / n);
            const double d1 = std::sqrt((k1_.array() / scale).square().sum() / n);
            double h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
            h0 = std::min(h0, opt_.max_step);
            const State f1 = f(t_ + dir * h0, State(x_ + (dir * h0) * k1_));
            ++stats_.evaluations;
            const double d2 = std::sqrt(((f1 - k1_).array() / scale).square().sum() / n) / h0;
            const double dmax = std::max(d1, d2);
            const double h1 =
                dmax <= 1e-15 ? std::max(1e-6, h0 * 1e-3) : std::pow(0.01 / dmax, 1.0 / 8.0);
            h_ = std::min({100.0 * h0, h1, opt_.max_step});
        }
        return adaptive_step(
            "DormandPrince853", opt_, stats_, t_, t_limit, h_, -1.0 / 8.0,
            [&](double h) { return attempt(f, h); },
            [&](double h, double t_new) {
                (void)h;
                x_ = x_new_;
                t_ = t_new;
                k1_ = k13_; // FSAL
            });
    }

    template <class Deriv> State integrate(Deriv &&f, double t0, const State &x0, double t1)
    {
        return integrate_adaptive(*this, f, t0, x0, t1, "DormandPrince853::integrate");
    }

  private:
    template <class Deriv> double attempt(Deriv &&f, double h)
    {
        constexpr double c2 = 0.526001519587677318785587544488e-01,
                         c3 = 0.789002279381515978178381316732e-01,
                         c4 = 0.118350341907227396726757197510e+00,
                         c5 = 0.281649658092772603273242802490e+00,
                         c6 = 0.333333333333333333333333333333e+00, c7 = 0.25e+00,
                         c8 = 0.307692307692307692307692307692e+00,
                         c9 = 0.651282051282051282051282051282e+00, c10 = 0.6e+00,
                         c11 = 0.857142857142857142857142857142e+00;
        constexpr double b1 = 5.42937341165687622380535766363e-2,
                         b6 = 4.45031289275240888144113950566e0,
                         b7 = 1.89151789931450038304281599044e0,
                         b8 = -5.8012039600105847814672114227e0,
                         b9 = 3.1116436695781989440891606237e-1,
                         b10 = -1.52160949662516078556178806805e-1,
                         b11 = 2.01365400804030348374776537501e-1,
                         b12 = 4.47106157277725905176885569043e-2;
        constexpr double bhh1 = 0.244094488188976377952755905512e+00,
                         bhh2 = 0.733846688281611857341361741547e+00,
                         bhh3 = 0.220588235294117647058823529412e-01;
        constexpr double er1 = 0.1312004499419488073250102996e-01,
                         er6 = -0.1225156446376204440720569753e+01,
                         er7 = -0.4957589496572501915214079952e+00,
                         er8 = 0.1664377182454986536961530415e+01,
                         er9 = -0.3503288487499736816886487290e+00,
                         er10 = 0.3341791187130174790297318841e+00,
                         er11 = 0.8192320648511571246570742613e-01,
                         er12 = -0.2235530786388629525884427845e-01;
        constexpr double a21 = 5.26001519587677318785587544488e-2;
        constexpr double a31 = 1.97250569845378994544595329183e-2,
                         a32 = 5.91751709536136983633785987549e-2;
        constexpr double a41 = 2.95875854768068491816892993775e-2,
                         a43 = 8.87627564304205475450678981324e-2;
        constexpr double a51 = 2.41365134159266685502369798665e-1,
                         a53 = -8.84549479328286085344864962717e-1,
                         a54 = 9.24834003261792003115737966543e-1;
        constexpr double a61 = 3.7037037037037037037037037037e-2,
                         a64 = 1.70828608729473871279604482173e-1,
                         a65 = 1.25467687566822425016691814123e-1;
        constexpr double a71 = 3.7109375e-2, a74 = 1.70252211019544039314978060272e-1,
                         a75 = 6.02165389804559606850219397283e-2, a76 = -1.7578125e-2;
        constexpr double a81 = 3.70920001185047927108779319836e-2,
                         a84 = 1.70383925712239993810214054705e-1,
                         a85 = 1.07262030446373284651809199168e-1,
                         a86 = -1.53194377486244017527936158236e-2,
                         a87 = 8.27378916381402288758473766002e-3;
        constexpr double a91 = 6.24110958716075717114429577812e-1,
                         a94 = -3.36089262944694129406857109825e0,
                         a95 = -8.68219346841726006818189891453e-1,
                         a96 = 2.75920996994467083049415600797e1,
                         a97 = 2.01540675504778934086186788979e1,
                         a98 = -4.34898841810699588477366255144e1;
        constexpr double a101 = 4.77662536438264365890433908527e-1,
                         a104 = -2.48811461997166764192642586468e0,
                         a105 = -5.90290826836842996371446475743e-1,
                         a106 = 2.12300514481811942347288949897e1,
                         a107 = 1.52792336328824235832596922938e1,
                         a108 = -3.32882109689848629194453265587e1,
                         a109 = -2.03312017085086261358222928593e-2;
        constexpr double a111 = -9.3714243008598732571704021658e-1,
                         a114 = 5.18637242884406370830023853209e0,
                         a115 = 1.09143734899672957818500254654e0,
                         a116 = -8.14978701074692612513997267357e0,
                         a117 = -1.85200656599969598641566180701e1,
                         a118 = 2.27394870993505042818970056734e1,
                         a119 = 2.49360555267965238987089396762e0,
                         a1110 = -3.0467644718982195003823669022e0;
        constexpr double a121 = 2.27331014751653820792359768449e0,
                         a124 = -1.05344954667372501984066689879e1,
                         a125 = -2.00087205822486249909675718444e0,
                         a126 = -1.79589318631187989172765950534e1,
                         a127 = 2.79488845294199600508499808837e1,
                         a128 = -2.85899827713502369474065508674e0,
                         a129 = -8.87285693353062954433549289258e0,
                         a1210 = 1.23605671757943030647266201528e1,
                         a1211 = 6.43392746015763530355970484046e-1;
        const State &k1 = k1_;
        const double t = t_;
        const State k2 = f(t + c2 * h, State(x_ + h * (a21 * k1)));
        const State k3 = f(t + c3 * h, State(x_ + h * (a31 * k1 + a32 * k2)));
        const State k4 = f(t + c4 * h, State(x_ + h * (a41 * k1 + a43 * k3)));
        const State k5 = f(t + c5 * h, State(x_ + h * (a51 * k1 + a53 * k3 + a54 * k4)));
        const State k6 = f(t + c6 * h, State(x_ + h * (a61 * k1 + a64 * k4 + a65 * k5)));
        const State k7 = f(t + c7 * h, State(x_ + h * (a71 * k1 + a74 * k4 + a75 * k5 + a76 * k6)));
        const State k8 =
            f(t + c8 * h, State(x_ + h * (a81 * k1 + a84 * k4 + a85 * k5 + a86 * k6 + a87 * k7)));
        const State k9 =
            f(t + c9 * h,
              State(x_ + h * (a91 * k1 + a94 * k4 + a95 * k5 + a96 * k6 + a97 * k7 + a98 * k8)));
        const State k10 =
            f(t + c10 * h, State(x_ + h * (a101 * k1 + a104 * k4 + a105 * k5 + a106 * k6 +
                                           a107 * k7 + a108 * k8 + a109 * k9)));
        const State k11 =
            f(t + c11 * h, State(x_ + h * (a111 * k1 + a114 * k4 + a115 * k5 + a116 * k6 +
                                           a117 * k7 + a118 * k8 + a119 * k9 + a1110 * k10)));
        const State k12 =
            f(t + h, State(x_ + h * (a121 * k1 + a124 * k4 + a125 * k5 + a126 * k6 + a127 * k7 +
                                     a128 * k8 + a129 * k9 + a1210 * k10 + a1211 * k11)));
        const State sum =
            b1 * k1 + b6 * k6 + b7 * k7 + b8 * k8 + b9 * k9 + b10 * k10 + b11 * k11 + b12 * k12;
        x_new_ = x_ + h * sum;
        stats_.evaluations += 11;
        const auto scale = opt_.abs_tol + opt_.rel_tol * x_.array().abs().max(x_new_.array().abs());
        const double e3 =
            ((sum - bhh1 * k1 - bhh2 * k9 - bhh3 * k12).array() / scale).square().sum();
        const double e5 = ((er1 * k1 + er6 * k6 + er7 * k7 + er8 * k8 + er9 * k9 + er10 * k10 +
                            er11 * k11 + er12 * k12)
                               .array() /
                           scale)
                              .square()
                              .sum();
        double deno = e5 + 0.01 * e3;
        if (deno <= 0.0) {
            deno = 1.0;
        }
        const double err = std::abs(h) * e5 / std::sqrt(static_cast<double>(x_.size()) * deno);
        if (std::isfinite(err) && err <= 1.0) {
            k13_ = f(t + h, x_new_); // FSAL: first stage of the next step
            ++stats_.evaluations;
        }
        return err;
    }

    AdaptiveOptions opt_;
    AdaptiveStats stats_;
    double t_ = 0.0, h_ = 0.0;
    State x_, k1_, x_new_, k13_;
    bool have_k1_ = false;
};

} // namespace adcs::sim
