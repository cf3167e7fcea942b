// Must show: our propagator against Orekit 13 over one day (ISS-like orbit,
// EIGEN-6S 20x20, Harris-Priester drag, SRP with conical shadow, Sun and
// Moon), position difference < 50 m after one day. The Orekit run is
// tools/golden/gen_orekit_propagation.py -> tests/golden/sim/orekit_one_day.json;
// both sides use the EOP lines of tests/golden/sim/finals2000A_2026-06.txt.
#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "adcs_sim/dynamics/orbit_models.hpp"
#include "adcs_sim/dynamics/propagator.hpp"
#include "adcs_sim/env/time.hpp"

// cmocka last: its fail() macro clashes with <ios>.
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
extern "C" {
#include <cmocka.h>
}

using namespace adcs::sim;

namespace
{

const char *kGolden = "tests/golden/sim/orekit_one_day.json";
const char *kEop = "tests/golden/sim/finals2000A_2026-06.txt";

nlohmann::json load_golden()
{
    std::ifstream in(kGolden);
    if (!in) {
        throw std::runtime_error(std::string("cannot open ") + kGolden);
    }
    return nlohmann::json::parse(in);
}

Eigen::Vector3d vec(const nlohmann::json &j)
{
    return Eigen::Vector3d(j[0].get<double>(), j[1].get<double>(), j[2].get<double>());
}

struct Run {
    OrbitVector x0;
    Instant epoch;
    std::shared_ptr<EopEnvironment> env;
};

Run setup(const nlohmann::json &g)
{
    Run r;
    r.epoch = instant_from_iso_utc(g["epoch_utc"].get<std::string>());
    r.x0 << vec(g["initial"]["r_eci_m"]), vec(g["initial"]["v_eci_m_s"]);
    r.env =
        std::make_shared<EopEnvironment>(std::make_shared<const EopTable>(EopTable::load(kEop)));
    return r;
}

OrbitForceConfig config_from(const nlohmann::json &g, bool drag, bool srp, bool third_body)
{
    OrbitForceConfig c;
    c.gravity = GravityOption::spherical_harmonics;
    c.degree = g["gravity"]["degree"].get<int>();
    c.order = g["gravity"]["order"].get<int>();
    c.mass_kg = g["mass_kg"].get<double>();
    c.area_m2 = g["drag"]["area_m2"].get<double>();
    c.cd = g["drag"]["cd"].get<double>();
    c.cr = g["srp"]["cr"].get<double>();
    c.hp_exponent = g["drag"]["n"].get<double>();
    c.drag = drag;
    c.srp = srp;
    c.third_body = third_body;
    return c;
}

AdaptiveOptions tight()
{
    AdaptiveOptions o = OrbitPropagator::default_options();
    o.rel_tol = 1e-13;
    o.abs_tol = 1e-7;
    return o;
}

// The Earth orientation and the ephemerides at the epoch against Orekit's.
void test_frames_match(void **)
{
    const nlohmann::json g = load_golden();
    Run r = setup(g);
    const EarthOrientation eo = r.env->orientation(r.epoch);
    Eigen::Matrix3d ore;
    for (int i = 0; i < 3; ++i) {
        for (int k = 0; k < 3; ++k) {
            ore(i, k) = g["gcrf_to_itrf_at_epoch"][i][k].get<double>();
        }
    }
    const double angle = Eigen::AngleAxisd(Eigen::Matrix3d(eo.dcm_EN * ore.transpose())).angle();
    const double sun = (r.env->sun_N_m(r.epoch) - vec(g["sun_gcrf_m_at_epoch"])).norm();
    const double moon = (r.env->moon_N_m(r.epoch) - vec(g["moon_gcrf_m_at_epoch"])).norm();
    std::printf("epoch: GCRF->ITRF differs from Orekit by %.3e rad (%.3f mm at 6800 km); Sun by "
                "%.1f km, Moon by %.2f km\n",
                angle, angle * 6.8e9, sun / 1e3, moon / 1e3);
    assert_true(angle < 5e-9); // < 3.4 cm at LEO radius
    assert_true(sun < 50e3);   // eraEpv00 vs DE-440
    assert_true(moon < 30e3);  // eraMoon98 vs DE-440
}

void test_one_day_against_orekit(void **)
{
    const nlohmann::json g = load_golden();
    Run r = setup(g);
    auto dyn = make_orbit_dynamics(r.epoch, config_from(g, true, true, true), r.env);
    OrbitPropagator prop(*dyn, r.x0, tight());
    double worst = 0.0;
    for (const auto &s : g["states"]) {
        const double t = s["t_s"].get<double>();
        const OrbitVector x = prop.propagate_to(t);
        const double dr = (x.head<3>() - vec(s["r_eci_m"])).norm();
        worst = std::max(worst, dr);
        if (static_cast<long>(t) % 21600 == 0) {
            std::printf("t = %6.0f s: |dr| = %8.4f m, |dv| = %.2e m/s\n", t, dr,
                        (x.tail<3>() - vec(s["v_eci_m_s"])).norm());
        }
    }
    const OrbitVector x = prop.propagate_to(g["duration_s"].get<double>());
    const double dr = (x.head<3>() - vec(g["final"]["r_eci_m"])).norm();
    std::printf("Orekit one day, all forces: final |dr| = %.4f m (worst hourly %.4f m), %ld steps, "
                "%ld evaluations\n",
                dr, worst, prop.stats().accepted, dyn->evaluations());
    assert_true(dr < 50.0);
}

// The same with partial force sets, to attribute any difference.
void test_partial_force_sets(void **)
{
    const nlohmann::json g = load_golden();
    for (const auto &item : g["partial_force_sets_final"].items()) {
        const auto &p = item.value();
        Run r = setup(g);
        auto dyn = make_orbit_dynamics(r.epoch,
                                       config_from(g, p["drag"].get<bool>(), p["srp"].get<bool>(),
                                                   p["third_body"].get<bool>()),
                                       r.env);
        OrbitPropagator prop(*dyn, r.x0, tight());
        const OrbitVector x = prop.propagate_to(g["duration_s"].get<double>());
        const double dr = (x.head<3>() - vec(p["r_eci_m"])).norm();
        std::printf("Orekit one day, %-24s final |dr| = %.4f m\n", item.key().c_str(), dr);
        assert_true(dr < 50.0);
    }
}

} // namespace

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_frames_match),
        cmocka_unit_test(test_one_day_against_orekit),
        cmocka_unit_test(test_partial_force_sets),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
