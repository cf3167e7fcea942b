// The flight firmware in closed loop with the simulator's truth (estimator_eval.hpp,
// closed_loop = true; docs/control.md, "Measured"): detumbling of the PyCubed 1.5U from
// 30 deg/s per axis within two orbits (B-cross and B-dot), the unattended mission sequence
// BOOT -> DETUMBLE -> MAG_CAL -> DIODE_CAL -> ESTIMATE -> SUN_POINT / NADIR_POINT, the
// sun-pointing accuracy, and the duty cycling (samples with the coils on are refused).
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "adcs/messages.h"
#include "adcs_sim/eval/estimator_eval.hpp"
#include "env_test_support.hpp"

using namespace adcs::sim;

namespace
{

constexpr double kOrbit_s = 5616.0; // 450 km circular

EstimatorEvalConfig tumbling()
{
    EstimatorEvalConfig c;
    c.closed_loop = true;
    c.omega0_deg_s = Eigen::Vector3d(30.0, 30.0, 30.0);
    c.duration_s = 2.0 * kOrbit_s;
    return c;
}

// The ideal detumble bound J w0 / (m_max B) for the slowest axis (docs/control.md).
double ideal_bound_s(const EstimatorEvalConfig &c, double b_T)
{
    double worst = 0.0;
    for (int i = 0; i < 3; ++i) {
        worst = std::max(worst, c.inertia_diag_kg_m2[i] * std::fabs(c.omega0_deg_s[i]) *
                                    3.14159265358979 / 180.0 / (0.1 * b_T));
    }
    return worst;
}

bool has_sequence(const ClosedLoopResult &l, const std::vector<int> &want)
{
    std::size_t k = 0;
    for (const ModeEvent &e : l.modes) {
        if (k < want.size() && e.mode == want[k]) {
            ++k;
        }
    }
    return k == want.size();
}

void test_detumble_bcross(void **)
{
    const EstimatorEvalConfig c = tumbling();
    const EstimatorEvalResult r = run_estimator_eval(c);
    const ClosedLoopResult &l = r.loop;
    const double bound = ideal_bound_s(c, l.mean_field_nT * 1e-9);
    std::printf("B-cross: |w0| %.1f deg/s -> detumbled (below 0.5 deg/s for 60 s) at %.0f s (%.2f "
                "orbits); ideal bound "
                "J w0 / (m B) at the mean |B| %.0f nT: %.0f s (ratio %.2f); final %.3f deg/s\n",
                l.omega0_deg_s, l.detumble_time_s, l.detumble_time_s / kOrbit_s, l.mean_field_nT,
                bound, l.detumble_time_s / bound, l.final_rate_deg_s);
    assert_true(l.detumble_time_s > 0.0 && l.detumble_time_s < 2.0 * kOrbit_s);
    assert_true(l.detumble_time_s > bound); // no law beats the bound
    assert_true(l.final_rate_deg_s < 1.0);
    assert_true(!l.modes.empty() && l.modes.front().mode == ADCS_ADCS_MODE_DETUMBLE);
    assert_int_equal(l.coil_on_samples, 0); // duty cycling: every sample with the coils off
}

void test_detumble_bdot(void **)
{
    EstimatorEvalConfig c = tumbling();
    c.params.emplace_back(static_cast<std::uint16_t>(10), 1.0f); // detumble_law = B-dot
    const EstimatorEvalResult r = run_estimator_eval(c);
    std::printf("B-dot: detumbled (below 0.5 deg/s for 60 s) at %.0f s (%.2f orbits)\n",
                r.loop.detumble_time_s, r.loop.detumble_time_s / kOrbit_s);
    assert_true(r.loop.detumble_time_s > 0.0 && r.loop.detumble_time_s < 2.0 * kOrbit_s);
}

EstimatorEvalConfig mission(float point_mode)
{
    EstimatorEvalConfig c = tumbling();
    c.duration_s = 8.0 * kOrbit_s;
    c.point_settle_s = 12000.0; // steady state: two orbits after entering the pointing mode
    // Nothing known on the ground: the firmware estimates the parasitic dipole itself
    // (control/dipole_est.h) while the coils are off in MAG_CAL, DIODE_CAL and ESTIMATE.
    c.params = {{static_cast<std::uint16_t>(1), point_mode}};
    return c;
}

void print_pointing(const char *name, const PointingStats &p)
{
    std::printf("%s pointing, %d steps more than 12000 s after entry: mean %.2f deg, 1-sigma %.2f "
                "deg, RMS %.2f deg (sunlit %.2f, eclipse %.2f), p95 %.2f deg\n",
                name, p.steps, p.mean_deg, p.std_deg, p.rms_deg, p.sunlit_rms_deg,
                p.eclipse_rms_deg, p.p95_deg);
}

void test_mission_sun(void **)
{
    const EstimatorEvalConfig c = mission(6.0f);
    const EstimatorEvalResult r = run_estimator_eval(c);
    const ClosedLoopResult &l = r.loop;
    std::printf("modes:");
    for (const ModeEvent &e : l.modes) {
        std::printf(" %d@%.0f", e.mode, e.t_s);
    }
    std::printf("\n");
    print_pointing("sun", l.sun);
    assert_true(
        has_sequence(l, {ADCS_ADCS_MODE_DETUMBLE, ADCS_ADCS_MODE_MAG_CAL, ADCS_ADCS_MODE_DIODE_CAL,
                         ADCS_ADCS_MODE_ESTIMATE, ADCS_ADCS_MODE_SUN_POINT}));
    assert_int_equal(l.final_mode, ADCS_ADCS_MODE_SUN_POINT);
    assert_int_equal(l.mag_cal_state, ADCS_CAL_STATE_CONVERGED);
    assert_int_equal(l.diode_cal_state, ADCS_CAL_STATE_CONVERGED);
    std::printf("residual dipole: estimate %.5f, %.5f, %.5f A m^2, truth %.5f, %.5f, %.5f\n",
                l.residual_dipole_est_Am2[0], l.residual_dipole_est_Am2[1],
                l.residual_dipole_est_Am2[2], c.residual_dipole_Am2[0], c.residual_dipole_Am2[1],
                c.residual_dipole_Am2[2]);
    assert_true((l.residual_dipole_est_Am2 - c.residual_dipole_Am2).norm() <
                0.1 * c.residual_dipole_Am2.norm());
    assert_true(l.sun.steps > 15000);
    assert_true(l.sun.rms_deg <= 10.0); // docs/control.md "Measured": <= 10 deg (1 sigma), as RMS
}

void test_mission_nadir(void **)
{
    const EstimatorEvalResult r = run_estimator_eval(mission(7.0f));
    print_pointing("nadir", r.loop.nadir);
    assert_true(has_sequence(r.loop, {ADCS_ADCS_MODE_DETUMBLE, ADCS_ADCS_MODE_MAG_CAL,
                                      ADCS_ADCS_MODE_DIODE_CAL, ADCS_ADCS_MODE_ESTIMATE,
                                      ADCS_ADCS_MODE_NADIR_POINT}));
    assert_true(r.loop.nadir.steps > 15000);
    assert_true(r.loop.nadir.rms_deg <= 10.0);
}

// Without the coils-off gap every sample is taken with the coils on: the firmware refuses
// them (no coupling model configured), loses the magnetometer and goes to SAFE, then back.
void test_coil_on_samples_refused(void **)
{
    EstimatorEvalConfig c = tumbling();
    c.duration_s = 400.0;
    c.params.emplace_back(static_cast<std::uint16_t>(22), 0.0f); // mag_settle_s = 0
    const EstimatorEvalResult r = run_estimator_eval(c);
    assert_true(r.loop.coil_on_samples > 0);
    assert_true(has_sequence(
        r.loop, {ADCS_ADCS_MODE_DETUMBLE, ADCS_ADCS_MODE_SAFE, ADCS_ADCS_MODE_DETUMBLE}));
    assert_true(r.loop.modes.size() > 2u && r.loop.modes[1].t_s >= 49.0 &&
                r.loop.modes[1].t_s <= 51.0); // MAG_LOSS after 50 refused samples
}

void test_refused_parameter(void **)
{
    EstimatorEvalConfig c = tumbling();
    c.duration_s = 10.0;
    c.params.emplace_back(static_cast<std::uint16_t>(20), 50.0f); // m_max beyond 10 A m^2
    bool thrown = false;
    try {
        (void)run_estimator_eval(c);
    } catch (const std::invalid_argument &) {
        thrown = true;
    }
    assert_true(thrown);
}

} // namespace

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_detumble_bcross),
        cmocka_unit_test(test_detumble_bdot),
        cmocka_unit_test(test_mission_sun),
        cmocka_unit_test(test_mission_nadir),
        cmocka_unit_test(test_coil_on_samples_refused),
        cmocka_unit_test(test_refused_parameter),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
