/* Magnetometer calibration: Jacobian against finite differences, recovery of
 * known parameters from a tumbling satellite in a dipole field (thresholds of
 * docs/calibration.md "Measured accuracy"), the coil-current bias model, and every refusal (too few
 * samples, planar data, unexcited coils, NaN, full buffer, bad config). */
#include "test_support.h"

#include <math.h>
#include <stdio.h>

#include "adcs/status.h"
#include "att_truth.h"
#include "../../firmware/calibration/mag_cal.h"

/* The solver's state is large; keep it out of the cmocka stack. */
static mag_cal_t g_cal;

typedef struct {
    double a, b, c, rho, phi, lam, bias[3];
    double K[3][3]; /* [nT/A] */
} truth_t;

static void truth_matrix(const truth_t *t, double T[9])
{
    T[0] = t->a;
    T[1] = 0.0;
    T[2] = 0.0;
    T[3] = t->b * sin(t->rho);
    T[4] = t->b * cos(t->rho);
    T[5] = 0.0;
    T[6] = t->c * sin(t->lam);
    T[7] = t->c * sin(t->phi) * cos(t->lam);
    T[8] = t->c * cos(t->phi) * cos(t->lam);
}

static truth_t default_truth(void)
{
    truth_t t;
    memset(&t, 0, sizeof t);
    t.a = 1.18;
    t.b = 0.84;
    t.c = 1.07;
    t.rho = 4.0 * TT_DEG;
    t.phi = -3.0 * TT_DEG;
    t.lam = 4.8 * TT_DEG;
    t.bias[0] = 2500.0;
    t.bias[1] = -3800.0;
    t.bias[2] = 1200.0;
    return t;
}

/* Fill g_cal with n samples, dt apart, of a tumbling satellite (att_truth.h);
 * coil currents (when coils != 0) switch between three patterns. */
static void fill(const truth_t *t, int n, double dt, double noise_nT, uint64_t seed, int coils,
                 int planar)
{
    tt_sim_t sim;
    double T[9];
    int k, i;
    truth_matrix(t, T);
    tt_sim_init(&sim, seed, 1e-5, 1e-7, 0.0);
    mag_cal_clear(&g_cal);
    for (k = 0; k < n; k++) {
        double g[3], bN[3], bB[3], m[3], cur[3] = {0.0, 0.0, 0.0};
        float mf[3], cf[3];
        tt_sim_step(&sim, dt, g);
        tt_field_N(&sim, bN);
        tt_rotate(sim.q_BN, bN, bB);
        if (planar) {
            /* field confined to the sensor's x-y plane: z never excited */
            double mag = sqrt(tt_dot(bB, bB)), h = sqrt(bB[0] * bB[0] + bB[1] * bB[1]);
            bB[0] *= mag / h;
            bB[1] *= mag / h;
            bB[2] = 0.0;
        }
        if (coils) {
            int phase = (k / 7) % 4;
            if (phase > 0) {
                cur[phase - 1] = (k % 2) ? 0.08 : -0.08;
            }
        }
        for (i = 0; i < 3; i++) {
            m[i] = T[3 * i] * bB[0] + T[3 * i + 1] * bB[1] + T[3 * i + 2] * bB[2] + t->bias[i] +
                   t->K[i][0] * cur[0] + t->K[i][1] * cur[1] + t->K[i][2] * cur[2] +
                   noise_nT * tt_gauss(&sim.rng);
            mf[i] = (float)m[i];
            cf[i] = (float)cur[i];
        }
        assert_int_equal(
            mag_cal_add_currents(&g_cal, mf, (float)sqrt(tt_dot(bB, bB)), coils ? cf : NULL),
            ADCS_OK);
    }
}

static void test_sizes_and_identity(void **state)
{
    mag_cal_params_t p;
    const float m[3] = {100.0f, -200.0f, 300.0f};
    float b[3], T[9];
    (void)state;
    printf("sizeof(mag_cal_t) = %u bytes (MAG_CAL_MAX_SAMPLES %d)\n", (unsigned)sizeof(mag_cal_t),
           MAG_CAL_MAX_SAMPLES);
    assert_true(sizeof(mag_cal_t) <= (size_t)MAG_CAL_MAX_SAMPLES * 7u * 4u + 64u);
    mag_cal_params_identity(&p);
    mag_cal_apply(&p, m, b);
    assert_float_equal(b[0], 100.0f, 1e-4f);
    assert_float_equal(b[1], -200.0f, 1e-4f);
    assert_float_equal(b[2], 300.0f, 1e-4f);
    /* apply() inverts the issue-4 model to round-off */
    p.a = 1.1f;
    p.b = 0.9f;
    p.c = 1.2f;
    p.rho_rad = 0.05f;
    p.phi_rad = -0.03f;
    p.lambda_rad = 0.07f;
    p.bias_nT[0] = 1000.0f;
    p.bias_nT[1] = -500.0f;
    p.bias_nT[2] = 250.0f;
    mag_cal_params_matrix(&p, T);
    {
        const float B[3] = {21000.0f, -13000.0f, 35000.0f};
        float mm[3];
        int i;
        for (i = 0; i < 3; i++) {
            mm[i] = T[3 * i] * B[0] + T[3 * i + 1] * B[1] + T[3 * i + 2] * B[2] + p.bias_nT[i];
        }
        mag_cal_apply(&p, mm, b);
        for (i = 0; i < 3; i++) {
            assert_float_equal(b[i], B[i], 0.02f);
        }
    }
}

/* Analytic gradient against central differences (double-checked per column). */
static void test_jacobian_finite_difference(void **state)
{
    float x[MAG_CAL_N_MAX], J[MAG_CAL_N_MAX], xp[MAG_CAL_N_MAX], xm[MAG_CAL_N_MAX];
    const float m[3] = {0.62f, -0.91f, 0.35f}, cur[3] = {0.4f, -0.7f, 0.9f};
    int i;
    (void)state;
    memset(x, 0, sizeof x);
    x[0] = 1.1f;
    x[1] = 0.85f;
    x[2] = 1.05f;
    x[3] = 0.07f;
    x[4] = -0.05f;
    x[5] = 0.08f;
    x[6] = 0.04f;
    x[7] = -0.06f;
    x[8] = 0.02f;
    for (i = MAG_CAL_N_BASE; i < MAG_CAL_N_MAX; i++) {
        x[i] = 0.01f * (float)(i - 12);
    }
    (void)mag_cal_residual(x, MAG_CAL_N_MAX, m, cur, 1.0f, J);
    for (i = 0; i < MAG_CAL_N_MAX; i++) {
        const float h = 1e-3f;
        float fd;
        memcpy(xp, x, sizeof x);
        memcpy(xm, x, sizeof x);
        xp[i] += h;
        xm[i] -= h;
        fd = (mag_cal_residual(xp, MAG_CAL_N_MAX, m, cur, 1.0f, NULL) -
              mag_cal_residual(xm, MAG_CAL_N_MAX, m, cur, 1.0f, NULL)) /
             (2.0f * h);
        if (fabsf(fd - J[i]) > 2e-3f * (1.0f + fabsf(J[i]))) {
            fail_msg("column %d: analytic %g, finite difference %g", i, (double)J[i], (double)fd);
        }
    }
}

static void check_fit(const truth_t *t, const mag_cal_params_t *p, const mag_cal_report_t *rep,
                      double noise)
{
    double ds = fmax(fabs(p->a - t->a), fmax(fabs(p->b - t->b), fabs(p->c - t->c)));
    double da = fmax(fabs(p->rho_rad - t->rho),
                     fmax(fabs(p->phi_rad - t->phi), fabs(p->lambda_rad - t->lam))) /
                TT_DEG;
    double db = 0.0;
    int i;
    for (i = 0; i < 3; i++) {
        db = fmax(db, fabs(p->bias_nT[i] - t->bias[i]));
    }
    printf("noise %.0f nT: max |scale err| %.2e, max |angle err| %.4f deg, max |bias err| %.1f nT, "
           "rms %.1f nT (%.3f x noise), %u iterations, condition %.1f\n",
           noise, ds, da, db, (double)rep->residual_rms_nT, rep->residual_rms_nT / noise,
           rep->iterations, (double)rep->condition);
    assert_true(ds < 2e-3);
    assert_true(da < 0.2);
    assert_true(db < 60.0);
    assert_true(rep->residual_rms_nT < 1.1 * noise);
}

/* Issue 6 thresholds at 30 and 100 nT noise, 1024 samples 10 s apart. */
static void test_recovers_truth(void **state)
{
    const double noises[2] = {30.0, 100.0};
    int k;
    (void)state;
    for (k = 0; k < 2; k++) {
        truth_t t = default_truth();
        mag_cal_params_t p;
        mag_cal_report_t rep;
        mag_cal_reset(&g_cal);
        fill(&t, MAG_CAL_MAX_SAMPLES, 10.0, noises[k], 11u + (uint64_t)k, 0, 0);
        assert_int_equal(mag_cal_count(&g_cal), MAG_CAL_MAX_SAMPLES);
        assert_int_equal(mag_cal_solve(&g_cal, &p, &rep), ADCS_OK);
        assert_int_equal(rep.status, MAG_CAL_STATUS_OK);
        assert_true(rep.initial_rms_nT < 20.0f * (float)noises[k]);
        check_fit(&t, &p, &rep, noises[k]);
        /* The reported sigma is consistent with the actual bias error (< 5 sigma). */
        assert_true(fabs(p.bias_nT[0] - t.bias[0]) < 5.0 * rep.sigma[6] + 1.0);
    }
}

/* Coil-current bias (Springmann & Cutler 2012): 3x3 K fitted with the rest. */
static void test_coil_model(void **state)
{
    truth_t t = default_truth();
    mag_cal_config_t cfg;
    mag_cal_params_t p;
    mag_cal_report_t rep;
    int r, j;
    double dk = 0.0;
    (void)state;
    t.K[0][0] = 9000.0;
    t.K[1][0] = -1500.0;
    t.K[1][1] = 8000.0;
    t.K[2][1] = 700.0;
    t.K[2][2] = 12000.0;
    t.K[0][2] = -2200.0;
    mag_cal_reset(&g_cal);
    mag_cal_config_default(&cfg);
    cfg.coil_model = 1u;
    assert_int_equal(mag_cal_configure(&g_cal, &cfg), ADCS_OK);
    fill(&t, MAG_CAL_MAX_SAMPLES, 10.0, 50.0, 5u, 1, 0);
    assert_int_equal(mag_cal_solve(&g_cal, &p, &rep), ADCS_OK);
    assert_int_equal(rep.n_params, MAG_CAL_N_MAX);
    assert_int_equal(p.coil_model, 1);
    for (r = 0; r < 3; r++) {
        for (j = 0; j < 3; j++) {
            dk = fmax(dk, fabs(p.coil_nT_per_A[r][j] - t.K[r][j]));
        }
    }
    printf("coil model: max |K err| %.0f nT/A (%.1f nT at 0.08 A)\n", dk, dk * 0.08);
    assert_true(dk * 0.08 < 60.0);
    check_fit(&t, &p, &rep, 50.0);
    /* Without the coil model the same data fit badly (the residual shows it). */
    cfg.coil_model = 0u;
    assert_int_equal(mag_cal_configure(&g_cal, &cfg), ADCS_OK);
    {
        int rc = mag_cal_solve(&g_cal, &p, &rep);
        printf("same data without coil model: status %s, rms %.0f nT\n",
               mag_cal_status_name(rep.status), (double)rep.residual_rms_nT);
        assert_true(rc != ADCS_OK || rep.residual_rms_nT > 2.0f * 50.0f);
    }
    /* Coil model requested but the coils never ran: K unobservable. */
    cfg.coil_model = 1u;
    assert_int_equal(mag_cal_configure(&g_cal, &cfg), ADCS_OK);
    fill(&t, 400, 10.0, 50.0, 6u, 0, 0);
    mag_cal_params_identity(&p);
    p.a = 42.0f;
    assert_int_equal(mag_cal_solve(&g_cal, &p, &rep), ADCS_ERR_RANGE);
    assert_int_equal(rep.status, MAG_CAL_STATUS_ILL_CONDITIONED);
    assert_float_equal(p.a, 42.0f, 0.0f); /* untouched */
}

static void test_refusals(void **state)
{
    truth_t t = default_truth();
    mag_cal_params_t p;
    mag_cal_report_t rep;
    mag_cal_config_t cfg;
    const float m[3] = {1.0f, 2.0f, 3.0f}, bad[3] = {1.0f, NAN, 3.0f};
    int k, rc;
    (void)state;
    mag_cal_reset(&g_cal);
    /* too few */
    fill(&t, 20, 10.0, 50.0, 3u, 0, 0);
    assert_int_equal(mag_cal_solve(&g_cal, &p, &rep), ADCS_ERR_RANGE);
    assert_int_equal(rep.status, MAG_CAL_STATUS_TOO_FEW);
    /* planar field: z scale and the angles are not observable */
    fill(&t, 600, 10.0, 50.0, 4u, 0, 1);
    rc = mag_cal_solve(&g_cal, &p, &rep);
    printf("planar data: status %s, condition %.3g\n", mag_cal_status_name(rep.status),
           (double)rep.condition);
    assert_int_equal(rc, ADCS_ERR_RANGE);
    assert_true(rep.status == MAG_CAL_STATUS_ILL_CONDITIONED ||
                rep.status == MAG_CAL_STATUS_DEGENERATE ||
                rep.status == MAG_CAL_STATUS_NOT_CONVERGED);
    /* a short arc (60 s of slow tumbling) is poorly observable too */
    fill(&t, 60, 1.0, 50.0, 8u, 0, 0);
    rc = mag_cal_solve(&g_cal, &p, &rep);
    printf("60 s arc: status %s, condition %.3g\n", mag_cal_status_name(rep.status),
           (double)rep.condition);
    assert_int_equal(rc, ADCS_ERR_RANGE);
    /* inputs */
    mag_cal_clear(&g_cal);
    assert_int_equal(mag_cal_add(NULL, m, 1.0f), ADCS_ERR_ARG);
    assert_int_equal(mag_cal_add(&g_cal, NULL, 1.0f), ADCS_ERR_ARG);
    assert_int_equal(mag_cal_add(&g_cal, bad, 1.0f), ADCS_ERR_NONFINITE);
    assert_int_equal(mag_cal_add(&g_cal, m, NAN), ADCS_ERR_NONFINITE);
    assert_int_equal(mag_cal_add(&g_cal, m, 0.0f), ADCS_ERR_RANGE);
    assert_int_equal(mag_cal_count(&g_cal), 0);
    for (k = 0; k < MAG_CAL_MAX_SAMPLES; k++) {
        assert_int_equal(mag_cal_add(&g_cal, m, 1.0f), ADCS_OK);
    }
    assert_int_equal(mag_cal_add(&g_cal, m, 1.0f), ADCS_ERR_RANGE);
    assert_int_equal(mag_cal_count(&g_cal), MAG_CAL_MAX_SAMPLES);
    assert_int_equal(mag_cal_solve(NULL, &p, &rep), ADCS_ERR_ARG);
    assert_int_equal(mag_cal_solve(&g_cal, NULL, &rep), ADCS_ERR_ARG);
    /* identical samples: degenerate, never a solution */
    assert_int_not_equal(mag_cal_solve(&g_cal, &p, NULL), ADCS_OK);
    /* configuration */
    mag_cal_config_default(&cfg);
    cfg.min_samples = 10u;
    assert_int_equal(mag_cal_configure(&g_cal, &cfg), ADCS_ERR_RANGE);
    mag_cal_config_default(&cfg);
    cfg.step_tol = -1.0f;
    assert_int_equal(mag_cal_configure(&g_cal, &cfg), ADCS_ERR_RANGE);
    mag_cal_config_default(&cfg);
    cfg.min_scale = 3.0f;
    assert_int_equal(mag_cal_configure(&g_cal, &cfg), ADCS_ERR_RANGE);
    assert_int_equal(mag_cal_configure(NULL, &cfg), ADCS_ERR_ARG);
    assert_string_equal(mag_cal_status_name(MAG_CAL_STATUS_ILL_CONDITIONED), "ILL_CONDITIONED");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sizes_and_identity),
        cmocka_unit_test(test_jacobian_finite_difference),
        cmocka_unit_test(test_recovers_truth),
        cmocka_unit_test(test_coil_model),
        cmocka_unit_test(test_refusals),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
