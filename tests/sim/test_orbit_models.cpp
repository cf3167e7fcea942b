// The real models behind the propagator's interfaces: gravity options against
// the propagator's own point-mass and J2 forms, configuration errors, the
// interpolation errors of the fast scheme (Sun/Moon nodes, IGRF nodes), and
// the IGRF source against direct synthesis.
#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>

#include "adcs_sim/env/data_path.hpp"
#include "adcs_sim/dynamics/kepler.hpp"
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

const char *kEop = "tests/golden/sim/finals2000A_2026-06.txt";

struct Fixture {
    Instant epoch = instant_from_iso_utc("2026-06-01T00:00:00Z");
    std::shared_ptr<const EopTable> eop = std::make_shared<const EopTable>(EopTable::load(kEop));
    OrbitVector x0;
    Fixture()
    {
        KeplerElements el{6378137.0 + 420e3, 0.0005, 51.6 * M_PI / 180, 0.5, 0.7, 0.1};
        Eigen::Vector3d r, v;
        cartesian_from_kepler(el, 3.986004415e14, r, v);
        x0 << r, v;
    }
};

void test_gravity_options(void **)
{
    Fixture f;
    auto env = std::make_shared<EopEnvironment>(f.eop);
    OrbitForceConfig c;
    c.drag = c.srp = c.third_body = false;
    c.gravity = GravityOption::point_mass;
    auto pm = make_orbit_dynamics(f.epoch, c, env);
    c.gravity = GravityOption::j2;
    auto j2 = make_orbit_dynamics(f.epoch, c, env);
    c.gravity = GravityOption::spherical_harmonics;
    c.degree = 2;
    c.order = 0;
    auto sh20 = make_orbit_dynamics(f.epoch, c, env);
    OrbitDynamics mine(f.epoch, env);
    mine.add(std::make_unique<PointMassGravity>(3.986004415e14));
    OrbitDynamics mine_j2(f.epoch, env);
    const IcgemGravityModel model = IcgemGravityModel::load(data_file("gravity/eigen-6s_d70.gfc"));
    const GravityCoefficients co = model.coefficients_at(f.epoch);
    mine_j2.add(std::make_unique<J2Gravity>(co.gm_m3_s2, co.radius_m, co.j2()));
    const Eigen::Vector3d a_pm = pm->derivative(100.0, f.x0).tail<3>();
    const Eigen::Vector3d a_j2 = j2->derivative(100.0, f.x0).tail<3>();
    const Eigen::Vector3d a_sh = sh20->derivative(100.0, f.x0).tail<3>();
    const Eigen::Vector3d b_pm = mine.derivative(100.0, f.x0).tail<3>();
    const Eigen::Vector3d b_j2 = mine_j2.derivative(100.0, f.x0).tail<3>();
    std::printf(
        "point mass vs ours %.2e, J2 vs ours %.2e, J2 vs degree 2 order 0 field %.2e (m/s^2)\n",
        (a_pm - b_pm).norm(), (a_j2 - b_j2).norm(), (a_j2 - a_sh).norm());
    assert_true((a_pm - b_pm).norm() < 1e-14 * a_pm.norm());
    assert_true((a_j2 - b_j2).norm() < 1e-13 * a_j2.norm());
    assert_true((a_j2 - a_sh).norm() < 1e-12 * a_j2.norm());
    assert_true((a_j2 - a_pm).norm() > 1e-3 * a_pm.norm()); // J2 is there
}

void test_bad_config(void **)
{
    Fixture f;
    auto env = std::make_shared<EopEnvironment>(f.eop);
    int thrown = 0;
    OrbitForceConfig c;
    c.degree = 71;
    c.order = 0;
    try {
        make_orbit_dynamics(f.epoch, c, env);
    } catch (const std::invalid_argument &) {
        ++thrown;
    }
    c = OrbitForceConfig{};
    c.order = 21;
    try {
        make_orbit_dynamics(f.epoch, c, env);
    } catch (const std::invalid_argument &) {
        ++thrown;
    }
    c = OrbitForceConfig{};
    c.mass_kg = -1.0;
    try {
        make_orbit_dynamics(f.epoch, c, env);
    } catch (const std::invalid_argument &) {
        ++thrown;
    }
    c = OrbitForceConfig{};
    c.gravity_file = "no/such/file.gfc";
    try {
        make_orbit_dynamics(f.epoch, c, env);
    } catch (const std::runtime_error &) {
        ++thrown;
    }
    try {
        EopEnvironment bad(nullptr);
    } catch (const std::invalid_argument &) {
        ++thrown;
    }
    assert_int_equal(thrown, 5);
}

// Sun and Moon interpolated between 60 s nodes against nodes 1 s apart.
void test_body_nodes_error(void **)
{
    Fixture f;
    OrbitVector x[2];
    const double nodes[2] = {1.0, 60.0};
    for (int k = 0; k < 2; ++k) {
        OrbitForceConfig c;
        c.body_node_step_s = nodes[k];
        auto dyn = make_orbit_dynamics(f.epoch, c, std::make_shared<EopEnvironment>(f.eop));
        OrbitPropagator p(*dyn, f.x0);
        x[k] = p.propagate_to(21600.0);
    }
    const double dr = (x[0] - x[1]).head<3>().norm();
    std::printf("Sun/Moon nodes 60 s vs 1 s, 6 h, all forces: |dr| = %.3e m\n", dr);
    assert_true(dr < 1e-3);
}

// The field the torque uses (1 s nodes, linear) against direct synthesis.
void test_field_nodes_error(void **)
{
    Fixture f;
    auto env = std::make_shared<EopEnvironment>(f.eop);
    auto igrf = std::make_shared<const IgrfModel>(IgrfModel::load(IgrfGeneration::igrf14));
    auto field = std::make_shared<IgrfFieldSource>(igrf, env);
    OrbitForceConfig c;
    auto dyn = make_orbit_dynamics(f.epoch, c, env);
    TruthState s0;
    s0.r_N_m = f.x0.head<3>();
    s0.v_N_m_s = f.x0.tail<3>();
    AttitudeConfig a;
    TruthPropagator tp(*dyn, s0, a, field);
    double worst = 0.0;
    for (int k = 0; k < 30000; ++k) {
        tp.step(0.1);
        if (k % 7 == 3) {
            const Eigen::Vector3d bi = tp.b_N_T();
            const TruthState s = tp.state();
            const Eigen::Vector3d be = field->b_N_T(tp.instant(), s.r_N_m);
            worst = std::max(worst, (bi - be).norm());
        }
    }
    // Direct: IgrfFieldSource equals the env synthesis (nT -> T).
    const IgrfCoefficients co = igrf->coefficients(decimal_year_utc(f.epoch));
    const Eigen::Vector3d direct =
        1e-9 * igrf_field_gcrf_nT(co, env->orientation(f.epoch), s0.r_N_m);
    const Eigen::Vector3d src = field->b_N_T(f.epoch, s0.r_N_m);
    std::printf("IGRF at 1 s nodes over 3000 s: worst interpolation error %.4f nT; source vs "
                "direct %.2e nT\n",
                worst * 1e9, (src - direct).norm() * 1e9);
    assert_true(worst < 0.1e-9);
    assert_true((src - direct).norm() < 1e-6 * direct.norm());
    assert_true(direct.norm() > 1e-5 && direct.norm() < 7e-5);
}

} // namespace

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_gravity_options),
        cmocka_unit_test(test_bad_config),
        cmocka_unit_test(test_body_nodes_error),
        cmocka_unit_test(test_field_nodes_error),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
