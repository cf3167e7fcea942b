/*
 * MEKF consistency (NEES) and an accuracy figure, against the double-precision
 * truth simulator of att_truth.h. Deterministic (fixed seeds).
 *
 * NEES (Bar-Shalom, Li & Kirubarajan 2001, sec. 5.4): for N Monte Carlo
 * runs the run-averaged NEES eps_bar(k) = (1/N) sum_i e_i(k)^T P_i(k)^-1 e_i(k)
 * of an n = 6 state is, for a consistent filter, chi^2(nN)/N distributed.
 */
#include "att_truth.h"

#include <stdio.h>

#include "adcs/status.h"
#include "../../firmware/math/att_math.h"
#include "../../firmware/estimation/mekf.h"
#include "../../firmware/estimation/sun_sensor.h"
#include "../../firmware/estimation/triad.h"

/* chi-square quantile by the Wilson & Hilferty (1931) approximation; for
 * k = 300 it agrees with the exact quantiles (regularised incomplete gamma)
 * to 6e-5 relative: 4.8133, 5.0782, 6.9975, 7.3369 after division by 50. */
static double chi2_quantile(double k, double z)
{
    double a = 2.0 / (9.0 * k);
    double c = 1.0 - a + z * sqrt(a);
    return k * c * c * c;
}

/* e^T P^-1 e for a symmetric positive definite 6x6 P (Cholesky, double). */
static double nees6(const float Pf[MEKF_N][MEKF_N], const double e[6])
{
    double L[6][6] = {{0}}, y[6];
    int i, j, k;
    for (i = 0; i < 6; i++) {
        for (j = 0; j <= i; j++) {
            double s = (double)Pf[i][j];
            for (k = 0; k < j; k++) {
                s -= L[i][k] * L[j][k];
            }
            if (i == j) {
                assert_true(s > 0.0);
                L[i][i] = sqrt(s);
            } else {
                L[i][j] = s / L[j][j];
            }
        }
    }
    for (i = 0; i < 6; i++) {
        double s = e[i];
        for (k = 0; k < i; k++) {
            s -= L[i][k] * y[k];
        }
        y[i] = s / L[i][i];
    }
    return tt_dot(y, y) + tt_dot(&y[3], &y[3]);
}

static void state_error(const tt_sim_t *s, const mekf_t *f, double e[6])
{
    double qe[4];
    int i;
    for (i = 0; i < 4; i++) {
        qe[i] = (double)f->q_BN[i];
    }
    tt_att_error(s->q_BN, qe, e);
    for (i = 0; i < 3; i++) {
        e[3 + i] = s->beta[i] - (double)f->bias_B_rad_s[i];
    }
}

static void measure(tt_sim_t *s, const double vN[3], double sigma, float mB[3], float rN[3])
{
    double vu[3], vb[3], m[3];
    int i;
    memcpy(vu, vN, sizeof vu);
    tt_unit(vu);
    tt_rotate(s->q_BN, vu, vb);
    tt_noisy_unit(&s->rng, vb, sigma, m);
    for (i = 0; i < 3; i++) {
        mB[i] = (float)m[i];
        rN[i] = (float)vN[i];
    }
}

#define NEES_RUNS 50
#define NEES_DT 0.1
#define NEES_STEPS 15000 /* 1500 s */
#define NEES_UPDATE_EVERY 10
#define NEES_CHECK_EVERY 100
#define NEES_CHECKS (NEES_STEPS / NEES_CHECK_EVERY)

static void test_nees_consistency(void **state)
{
    static double nees_sum[NEES_CHECKS];
    const double sigma_mag = 0.5 * TT_DEG, sigma_sun = 0.01;
    mekf_config_t cfg;
    double lo95, hi95, lo99, hi99, grand = 0.0, grand_att = 0.0;
    int in95 = 0, in99 = 0, run, k, c, n_eclipse_updates = 0, n_gated = 0;
    (void)state;
    memset(nees_sum, 0, sizeof nees_sum);
    mekf_config_default(&cfg);
    for (run = 0; run < NEES_RUNS; run++) {
        tt_sim_t sim;
        mekf_t f;
        double e0[3], dq[4], qhat[4];
        float qf[4], P0[9] = {0};
        const double s0 = 2.0 * TT_DEG;
        int i;
        tt_sim_init(&sim, 1000u + (uint64_t)run, (double)cfg.gyro_arw_rad_sqrt_s,
                    (double)cfg.gyro_rrw_rad_s_sqrt_s, (double)cfg.p0_bias_rad_s);
        assert_int_equal(mekf_init(&f, &cfg), ADCS_OK);
        /* initial estimate drawn from the initial covariance: consistent start */
        for (i = 0; i < 3; i++) {
            e0[i] = s0 * tt_gauss(&sim.rng);
            P0[4 * i] = (float)(s0 * s0);
        }
        for (i = 0; i < 3; i++) {
            e0[i] = -e0[i];
        }
        tt_err_quat(e0, dq);
        tt_qmul(dq, sim.q_BN, qhat);
        for (i = 0; i < 4; i++) {
            qf[i] = (float)qhat[i];
        }
        assert_int_equal(mekf_set_attitude(&f, qf, P0), ADCS_OK);
        for (k = 0; k < NEES_STEPS; k++) {
            double g[3];
            float gf[3];
            tt_sim_step(&sim, NEES_DT, g);
            for (i = 0; i < 3; i++) {
                gf[i] = (float)g[i];
            }
            assert_int_equal(mekf_propagate(&f, gf, (float)NEES_DT), ADCS_OK);
            if ((k + 1) % NEES_UPDATE_EVERY == 0) {
                double bN[3], sN[3];
                float mB[3], rN[3];
                mekf_update_result_t res;
                tt_field_N(&sim, bN);
                measure(&sim, bN, sigma_mag, mB, rN);
                assert_int_equal(mekf_mag_update(&f, mB, rN, (float)sigma_mag, &res), ADCS_OK);
                n_gated += res == MEKF_UPDATE_GATED;
                if (!tt_in_shadow(&sim)) {
                    tt_sun_N(sN);
                    measure(&sim, sN, sigma_sun, mB, rN);
                    assert_int_equal(mekf_sun_update(&f, mB, rN, (float)sigma_sun, &res), ADCS_OK);
                    n_gated += res == MEKF_UPDATE_GATED;
                } else {
                    n_eclipse_updates++;
                }
            }
            if ((k + 1) % NEES_CHECK_EVERY == 0) {
                double e[6];
                state_error(&sim, &f, e);
                nees_sum[(k + 1) / NEES_CHECK_EVERY - 1] += nees6(f.P, e);
            }
        }
        assert_int_equal(f.n_resets, 0);
    }
    lo95 = chi2_quantile(6.0 * NEES_RUNS, -1.959964) / NEES_RUNS;
    hi95 = chi2_quantile(6.0 * NEES_RUNS, 1.959964) / NEES_RUNS;
    lo99 = chi2_quantile(6.0 * NEES_RUNS, -2.575829) / NEES_RUNS;
    hi99 = chi2_quantile(6.0 * NEES_RUNS, 2.575829) / NEES_RUNS;
    for (c = 0; c < NEES_CHECKS; c++) {
        double a = nees_sum[c] / NEES_RUNS;
        grand += a;
        in95 += a >= lo95 && a <= hi95;
        in99 += a >= lo99 && a <= hi99;
    }
    grand /= NEES_CHECKS;
    (void)grand_att;
    printf("nees: %d runs x %d checkpoints (every %.0f s over %.0f s), n = 6\n", NEES_RUNS,
           NEES_CHECKS, NEES_CHECK_EVERY * NEES_DT, NEES_STEPS * NEES_DT);
    printf("nees: 95%% bounds [%.3f, %.3f], 99%% bounds [%.3f, %.3f]\n", lo95, hi95, lo99, hi99);
    printf("nees: time-averaged ANEES %.3f; checkpoints inside 95%%: %d/%d, inside 99%%: %d/%d\n",
           grand, in95, NEES_CHECKS, in99, NEES_CHECKS);
    printf("nees: %d eclipse (mag-only) update epochs, %d gated updates\n", n_eclipse_updates,
           n_gated);
    assert_true(grand >= lo95 && grand <= hi95);
    assert_true(in99 >= (95 * NEES_CHECKS) / 100);
    assert_true(n_eclipse_updates > 0);
}

/* ---------------------------------------------------------------- accuracy figure */

#define ACC_RUNS 10
#define ACC_DT 0.1
#define ACC_STEPS 111000 /* 11100 s, two orbits */
#define ACC_SETTLE_S 600.0

static void test_accuracy_bmx160(void **state)
{
    mekf_config_t cfg;
    sun_sensor_config_t scfg;
    const double mag_noise_nT = 500.0, mag_lsb_nT = 300.0, diode_noise = 0.01;
    double ss_lit = 0.0, ss_ecl = 0.0, max_lit = 0.0, max_ecl = 0.0;
    long n_lit = 0, n_ecl = 0;
    int run, k, i;
    (void)state;
    mekf_config_default(&cfg);
    sun_sensor_config_default(&scfg);
    for (run = 0; run < ACC_RUNS; run++) {
        tt_sim_t sim;
        mekf_t f;
        sun_sensor_t ss;
        double t_init = -1.0;
        tt_sim_init(&sim, 5000u + (uint64_t)run, (double)cfg.gyro_arw_rad_sqrt_s,
                    (double)cfg.gyro_rrw_rad_s_sqrt_s, (double)cfg.p0_bias_rad_s);
        assert_int_equal(mekf_init(&f, &cfg), ADCS_OK);
        assert_int_equal(sun_sensor_init(&ss, &scfg), ADCS_OK);
        for (k = 0; k < ACC_STEPS; k++) {
            double g[3], bN[3], bB[3], sN[3], sB[3], err;
            float gf[3], mB[3], bNf[3], sNf[3], cur[6], msig;
            sun_sensor_result_t sr;
            tt_sim_step(&sim, ACC_DT, g);
            for (i = 0; i < 3; i++) {
                gf[i] = (float)g[i];
            }
            if (f.initialised) {
                assert_int_equal(mekf_propagate(&f, gf, (float)ACC_DT), ADCS_OK);
            }
            if ((k + 1) % 10 != 0) {
                continue;
            }
            /* magnetometer: field + white noise, quantised to the 0.3 uT LSB */
            tt_field_N(&sim, bN);
            tt_rotate(sim.q_BN, bN, bB);
            for (i = 0; i < 3; i++) {
                double m = bB[i] + mag_noise_nT * tt_gauss(&sim.rng);
                mB[i] = (float)(mag_lsb_nT * floor(m / mag_lsb_nT + 0.5));
                bNf[i] = (float)bN[i];
            }
            msig = (float)(sqrt(mag_noise_nT * mag_noise_nT + mag_lsb_nT * mag_lsb_nT / 12.0) /
                           sqrt(tt_dot(bB, bB)));
            /* photodiodes: cosine response, 1 % of full scale noise, dark in shadow */
            tt_sun_N(sN);
            tt_rotate(sim.q_BN, sN, sB);
            for (i = 0; i < 6; i++) {
                double cosang = (i % 2 == 0 ? 1.0 : -1.0) * sB[i / 2];
                double lit = tt_in_shadow(&sim) ? 0.0 : fmax(0.0, cosang);
                cur[i] = (float)(lit + diode_noise * tt_gauss(&sim.rng));
            }
            for (i = 0; i < 3; i++) {
                sNf[i] = (float)sN[i];
            }
            assert_int_equal(sun_sensor_solve(&ss, cur, 6u, 0x3Fu, &sr), ADCS_OK);
            if (!f.initialised) {
                float q[4], P[9];
                if (sr.quality == SUN_QUALITY_GOOD &&
                    triad_solve(mB, bNf, msig, sr.sun_B, sNf, sr.sigma_rad, 10.0f * (float)TT_DEG,
                                q, P) == ADCS_OK) {
                    assert_int_equal(mekf_set_attitude(&f, q, P), ADCS_OK);
                    t_init = sim.t_s;
                }
                continue;
            }
            ADCS_IGNORE_STATUS(mekf_mag_update(&f, mB, bNf, msig, NULL));
            if (sr.quality == SUN_QUALITY_GOOD) {
                ADCS_IGNORE_STATUS(mekf_sun_update(&f, sr.sun_B, sNf, sr.sigma_rad, NULL));
            }
            if (sim.t_s - t_init < ACC_SETTLE_S) {
                continue;
            }
            {
                double qe[4];
                for (i = 0; i < 4; i++) {
                    qe[i] = (double)f.q_BN[i];
                }
                err = tt_angle(sim.q_BN, qe) / TT_DEG;
            }
            if (tt_in_shadow(&sim)) {
                ss_ecl += err * err;
                n_ecl++;
                max_ecl = fmax(max_ecl, err);
            } else {
                ss_lit += err * err;
                n_lit++;
                max_lit = fmax(max_lit, err);
            }
        }
        assert_true(f.initialised);
    }
    assert_true(n_lit > 0 && n_ecl > 0);
    printf("accuracy: BMX160-class gyro 0.007 deg/s/rtHz, rate random walk %.1e rad/s^1.5, "
           "mag %.0f nT rms + %.0f nT LSB, diodes 1 %%, 1 Hz updates, 10 Hz gyro\n",
           (double)cfg.gyro_rrw_rad_s_sqrt_s, mag_noise_nT, mag_lsb_nT);
    printf("accuracy: %d runs x 2 orbits after %.0f s settling: RMS attitude error sunlit %.3f "
           "deg (max %.3f, %ld s), eclipse %.3f deg (max %.3f, %ld s)\n",
           ACC_RUNS, ACC_SETTLE_S, sqrt(ss_lit / (double)n_lit), max_lit, n_lit,
           sqrt(ss_ecl / (double)n_ecl), max_ecl, n_ecl);
    assert_true(sqrt(ss_lit / (double)n_lit) < 1.0);
    assert_true(sqrt(ss_ecl / (double)n_ecl) < 2.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_nees_consistency),
        cmocka_unit_test(test_accuracy_bmx160),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
