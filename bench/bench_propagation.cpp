// Benchmark of the truth propagation: simulated seconds per wall-clock second
// for the full model (EIGEN-6S 20x20, Harris-Priester drag, SRP with conical
// shadow, Sun and Moon, IERS Earth orientation with EOP, IGRF-14 field, gravity-
// gradient and magnetic torques) with 0.1 s attitude steps, and the cost of
// each piece. Built and run by `make bench` (from the repository root).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

#include "bench_timer.hpp"
#include "adcs_sim/env/igrf.hpp"
#include "adcs_sim/dynamics/kepler.hpp"
#include "adcs_sim/dynamics/orbit_models.hpp"
#include "adcs_sim/dynamics/propagator.hpp"
#include "adcs_sim/env/time.hpp"

using namespace adcs::sim;
using Clock = std::chrono::steady_clock;

namespace
{

volatile double g_sink = 0.0; // keeps the optimiser from dropping timed work

template <class F> double per_call_us(int n, F &&f)
{
    return 1e-3 * bench::ns_per_call(
                      n, [&](int k) { f(static_cast<double>(k)); }, 1);
}

} // namespace

int main()
{
    const Instant epoch = instant_from_iso_utc("2026-06-01T00:00:00Z");
    auto eop = std::make_shared<const EopTable>(
        EopTable::load("tests/golden/sim/finals2000A_2026-06.txt"));
    auto env = std::make_shared<EopEnvironment>(eop);
    OrbitForceConfig cfg; // defaults: 20x20, drag, SRP, third body, 4 kg, 0.03 m^2
    auto dyn = make_orbit_dynamics(epoch, cfg, env);
    auto igrf = std::make_shared<const IgrfModel>(IgrfModel::load(IgrfGeneration::igrf14));
    auto field = std::make_shared<IgrfFieldSource>(igrf, env);

    KeplerElements el{6378137.0 + 420e3, 0.0005, 51.6 * M_PI / 180, 0.5, 0.7, 0.1};
    Eigen::Vector3d r0, v0;
    cartesian_from_kepler(el, 3.986004415e14, r0, v0);
    TruthState s0;
    s0.r_N_m = r0;
    s0.v_N_m_s = v0;
    s0.q_BN = quat_normalize(Quat(0.9, 0.1, -0.2, 0.3));
    s0.omega_BN_B_rad_s = Eigen::Vector3d(0.02, -0.01, 0.03);
    AttitudeConfig acfg;
    acfg.inertia_B_kg_m2 << 0.035, 0.001, -0.002, 0.001, 0.04, 0.0015, -0.002, 0.0015, 0.01;
    acfg.residual_dipole_B_Am2 = Eigen::Vector3d(1e-3, -2e-3, 5e-4);
    acfg.gyro_bias_sigma_rad_s_sqrt_s = 1e-6;
    acfg.seed = 20260601;

    // Whole-system run: one day of simulated time at 0.1 s attitude steps.
    const double sim_s = 86400.0, dt = 0.1; // one simulated day
    TruthPropagator tp(*dyn, s0, acfg, field);
    tp.set_dipole_B(Eigen::Vector3d(0.05, -0.02, 0.01));
    const long steps = static_cast<long>(sim_s / dt + 0.5);
    const auto t0 = Clock::now();
    for (long k = 0; k < steps; ++k) {
        tp.step(dt);
    }
    const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
    g_sink = tp.state().r_N_m.x();
    std::printf("truth propagation (20x20 gravity, drag, SRP, Sun+Moon, EOP, IGRF-14, 0.1 s "
                "attitude steps):\n");
    std::printf("  %.0f s simulated in %.3f s wall: %.0fx real time\n", sim_s, wall, sim_s / wall);
    std::printf("  orbit: %ld steps, %ld derivative evaluations (%.1f per simulated minute)\n",
                tp.orbit().stats().accepted, dyn->evaluations(),
                60.0 * static_cast<double>(dyn->evaluations()) / sim_s);

    // Pieces.
    const OrbitVector x = (OrbitVector() << r0, v0).finished();
    const double us_deriv =
        per_call_us(200000, [&](double k) { g_sink = dyn->derivative(1e-3 * k, x)(3); });
    OrbitForceConfig grav_only = cfg;
    grav_only.drag = grav_only.srp = grav_only.third_body = false;
    auto dyn_g = make_orbit_dynamics(epoch, grav_only, env);
    const double us_grav =
        per_call_us(200000, [&](double k) { g_sink = dyn_g->derivative(1e-3 * k, x)(3); });
    TruthState s1 = s0;
    OrbitForceConfig pm = cfg;
    pm.gravity = GravityOption::point_mass;
    pm.drag = pm.srp = pm.third_body = false;
    auto dyn_pm = make_orbit_dynamics(epoch, pm, env);
    TruthPropagator tp_pm(*dyn_pm, s1, acfg, field);
    const double us_att = per_call_us(200000, [&](double) { tp_pm.step(dt); });
    std::printf("pieces (per call; the environment models' costs: bench_env):\n");
    std::printf("  orbit derivative, all forces            %8.3f us\n", us_deriv);
    std::printf("  orbit derivative, 20x20 gravity only    %8.3f us\n", us_grav);
    std::printf("  attitude step (RK4, torques, 0.1 s, point-mass orbit) %8.3f us\n", us_att);
    return 0;
}
