/* MEKF unit tests: conventions, Jacobians against finite differences,
 * gating, NaN/Inf rejection, divergence handling, argument errors. */
#include "att_truth.h"

#include <float.h>

#include "adcs/messages.h"
#include "adcs/status.h"
#include "../../firmware/math/att_math.h"
#include "../../firmware/estimation/mekf.h"

static void to_float_q(const double q[4], float f[4])
{
    int i;
    for (i = 0; i < 4; i++) {
        f[i] = (float)q[i];
    }
}

static void to_double_q(const float f[4], double q[4])
{
    int i;
    for (i = 0; i < 4; i++) {
        q[i] = (double)f[i];
    }
}

static mekf_t make_filter(void)
{
    mekf_t f;
    mekf_config_t c;
    mekf_config_default(&c);
    assert_int_equal(mekf_init(&f, &c), ADCS_OK);
    return f;
}

/* The quaternion helpers agree with the double reference and with R(q). */
static void test_quat_conventions(void **state)
{
    test_rng_t r;
    int k, i;
    (void)state;
    test_rng_seed(&r, 11);
    for (k = 0; k < 100; k++) {
        double q[4], p[4], pq[4], v[3], a[3], b[3], vd[3];
        float qf[4], pf[4], pqf[4], vf[3], of[3], R[9], qback[4];
        tt_random_quat(&r, q);
        tt_random_quat(&r, p);
        to_float_q(q, qf);
        to_float_q(p, pf);
        for (i = 0; i < 3; i++) {
            v[i] = tt_gauss(&r);
            vf[i] = (float)v[i];
        }
        /* rotation */
        att_quat_rotate(qf, vf, of);
        tt_rotate(q, v, vd);
        for (i = 0; i < 3; i++) {
            assert_true(fabs((double)of[i] - vd[i]) < 1e-5 * (1.0 + fabs(vd[i])));
        }
        /* composition: R(p (x) q) = R(p) R(q) */
        att_quat_mul(pf, qf, pqf);
        tt_qmul(p, q, pq);
        tt_rotate(q, v, a);
        tt_rotate(p, a, b);
        tt_rotate(pq, v, a);
        for (i = 0; i < 3; i++) {
            assert_true(fabs(a[i] - b[i]) < 1e-12);
            assert_true(fabs((double)pqf[i] - pq[i]) < 1e-6);
        }
        /* DCM round trip (Shepperd) */
        att_quat_to_dcm(qf, R);
        att_dcm_to_quat(R, qback);
        {
            double qb[4];
            to_double_q(qback, qb);
            assert_true(tt_angle(q, qb) < 1e-5);
        }
    }
}

/* Propagation follows dR_BN/dt = -[w x] R_BN: a fixed inertial vector seen in
 * the body moves as dv_B/dt = -w x v_B. Checked without any quaternion formula. */
static void test_propagation_sign(void **state)
{
    mekf_t f = make_filter();
    float w[3] = {0.03f, -0.02f, 0.05f}, vN[3] = {0.3f, -0.5f, 0.8f}, v0[3], v1[3], c[3];
    const float dt = 0.01f;
    int i;
    (void)state;
    f.q_BN[0] = 0.8f;
    f.q_BN[1] = 0.2f;
    f.q_BN[2] = -0.4f;
    f.q_BN[3] = 0.4f;
    ADCS_IGNORE_STATUS(att_quat_normalize(f.q_BN));
    att_quat_rotate(f.q_BN, vN, v0);
    assert_int_equal(mekf_propagate(&f, w, dt), ADCS_OK);
    att_quat_rotate(f.q_BN, vN, v1);
    att_cross3(w, v0, c);
    for (i = 0; i < 3; i++) {
        assert_true(fabsf((v1[i] - v0[i]) / dt + c[i]) < 2e-3f);
    }
}

/* Phi against central differences of the filter's own nonlinear propagation. */
static void check_phi(const float w_meas[3], float dt)
{
    mekf_t nom = make_filter();
    float Phi[MEKF_N * MEKF_N], Q[MEKF_N * MEKF_N], w_hat[3];
    const float eps = 1e-3f;
    double qn1[4];
    int i, j;
    nom.q_BN[0] = 0.5f;
    nom.q_BN[1] = 0.5f;
    nom.q_BN[2] = -0.5f;
    nom.q_BN[3] = 0.5f;
    nom.bias_B_rad_s[0] = 0.01f;
    nom.bias_B_rad_s[1] = -0.02f;
    nom.bias_B_rad_s[2] = 0.005f;
    for (i = 0; i < 3; i++) {
        w_hat[i] = w_meas[i] - nom.bias_B_rad_s[i];
    }
    mekf_transition(w_hat, dt, 1e-4f, 1e-6f, Phi, Q);
    {
        mekf_t n1 = nom;
        assert_int_equal(mekf_propagate(&n1, w_meas, dt), ADCS_OK);
        to_double_q(n1.q_BN, qn1);
    }
    for (j = 0; j < MEKF_N; j++) {
        double col[MEKF_N];
        double ep[3], em[3];
        mekf_t fp = nom, fm = nom;
        if (j < 3) {
            float d[3] = {0.0f, 0.0f, 0.0f}, dq[4], qt[4];
            d[j] = eps;
            att_err_quat(d, dq);
            att_quat_mul(dq, nom.q_BN, qt);
            memcpy(fp.q_BN, qt, sizeof qt);
            d[j] = -eps;
            att_err_quat(d, dq);
            att_quat_mul(dq, nom.q_BN, qt);
            memcpy(fm.q_BN, qt, sizeof qt);
        } else {
            fp.bias_B_rad_s[j - 3] += eps;
            fm.bias_B_rad_s[j - 3] -= eps;
        }
        assert_int_equal(mekf_propagate(&fp, w_meas, dt), ADCS_OK);
        assert_int_equal(mekf_propagate(&fm, w_meas, dt), ADCS_OK);
        {
            double qp[4], qm[4];
            to_double_q(fp.q_BN, qp);
            to_double_q(fm.q_BN, qm);
            tt_att_error(qp, qn1, ep);
            tt_att_error(qm, qn1, em);
        }
        for (i = 0; i < 3; i++) {
            col[i] = (ep[i] - em[i]) / (2.0 * (double)eps);
            col[i + 3] = (double)((fp.bias_B_rad_s[i] - nom.bias_B_rad_s[i]) -
                                  (fm.bias_B_rad_s[i] - nom.bias_B_rad_s[i])) /
                         (2.0 * (double)eps);
        }
        for (i = 0; i < MEKF_N; i++) {
            double phi = (double)Phi[MEKF_N * i + j];
            if (fabs(col[i] - phi) > 2e-3) {
                fail_msg("Phi[%d][%d] = %.6f, finite difference %.6f (dt %.3f)", i, j, phi, col[i],
                         (double)dt);
            }
        }
    }
}

static void test_phi_finite_difference(void **state)
{
    float fast[3] = {0.3f, -0.5f, 0.4f};       /* |w dt| ~ 0.35 rad: closed form */
    float slow[3] = {0.012f, -0.018f, 0.009f}; /* |w dt| < 1e-2: series branch */
    (void)state;
    check_phi(fast, 0.5f);
    check_phi(slow, 0.2f);
    check_phi(fast, 2.0f);
}

/* Q: symmetric, the documented blocks. */
static void test_process_noise(void **state)
{
    float w[3] = {0.1f, 0.0f, 0.0f}, Phi[36], Q[36];
    const float sv = 2e-4f, su = 3e-6f, dt = 0.5f;
    int i, j;
    (void)state;
    mekf_transition(w, dt, sv, su, Phi, Q);
    for (i = 0; i < 6; i++) {
        for (j = 0; j < 6; j++) {
            assert_true(Q[6 * i + j] == Q[6 * j + i]);
        }
    }
    assert_float_equal(Q[0], sv * sv * dt + su * su * dt * dt * dt / 3.0f, 1e-14f);
    assert_float_equal(Q[3], -0.5f * su * su * dt * dt, 1e-16f);
    assert_float_equal(Q[21], su * su * dt, 1e-16f);
    assert_float_equal(Q[1], 0.0f, 0.0f);
}

/* H of the unit-vector model against central differences of
 * t_i^T R(dq(dtheta) (x) q) r computed in double. */
static void test_vector_jacobian_finite_difference(void **state)
{
    test_rng_t r;
    int k, i, j;
    (void)state;
    test_rng_seed(&r, 21);
    for (k = 0; k < 50; k++) {
        double q[4], ref[3];
        float qf[4], reff[3], pred[3], t1[3], t2[3], H[12];
        tt_random_quat(&r, q);
        for (i = 0; i < 3; i++) {
            ref[i] = tt_gauss(&r) * 3e4; /* any length, e.g. nT */
            reff[i] = (float)ref[i];
        }
        to_float_q(q, qf);
        to_double_q(qf, q);
        assert_int_equal(mekf_vector_model(qf, reff, pred, t1, t2, H), ADCS_OK);
        /* basis orthonormal and perpendicular to the prediction */
        assert_true(fabsf(att_dot3(t1, t2)) < 1e-6f);
        assert_true(fabsf(att_dot3(t1, pred)) < 1e-6f);
        assert_true(fabsf(att_dot3(t2, pred)) < 1e-6f);
        assert_true(fabsf(att_norm3(t1) - 1.0f) < 1e-6f && fabsf(att_norm3(t2) - 1.0f) < 1e-6f);
        for (j = 0; j < 3; j++) {
            const double eps = 1e-6;
            double d[3] = {0.0, 0.0, 0.0}, dq[4], qp[4], qm[4], bp[3], bm[3], ru[3];
            memcpy(ru, ref, sizeof ru);
            tt_unit(ru);
            d[j] = eps;
            tt_err_quat(d, dq);
            tt_qmul(dq, q, qp);
            d[j] = -eps;
            tt_err_quat(d, dq);
            tt_qmul(dq, q, qm);
            tt_rotate(qp, ru, bp);
            tt_rotate(qm, ru, bm);
            for (i = 0; i < 2; i++) {
                const float *t = (i == 0) ? t1 : t2;
                double td[3] = {(double)t[0], (double)t[1], (double)t[2]};
                double fd = (tt_dot(td, bp) - tt_dot(td, bm)) / (2.0 * eps);
                double h = (double)H[MEKF_N * i + j];
                if (fabs(fd - h) > 2e-6) {
                    fail_msg("H[%d][%d] = %.8f, finite difference %.8f", i, j, h, fd);
                }
            }
        }
        for (i = 0; i < 2; i++) {
            for (j = 3; j < 6; j++) {
                assert_true(H[MEKF_N * i + j] == 0.0f);
            }
        }
    }
}

/* A consistent measurement is applied and shrinks P; the result matches the
 * truth direction better than before. */
static void test_update_applies(void **state)
{
    mekf_t f = make_filter();
    float P[9] = {1e-3f, 0, 0, 0, 1e-3f, 0, 0, 0, 1e-3f};
    float bN[3] = {2e4f, -1e4f, 3e4f}, bB[3], sN[3] = {0.0f, 1.0f, 0.0f}, sB[3];
    float qt[4] = {1.0f, 0.0f, 0.0f, 0.0f}, e0[3] = {0.02f, -0.01f, 0.015f}, dq[4], p_before;
    mekf_update_result_t res;
    (void)state;
    att_quat_rotate(qt, bN, bB);
    att_quat_rotate(qt, sN, sB);
    att_err_quat(e0, dq);
    assert_int_equal(mekf_set_attitude(&f, dq, P), ADCS_OK);
    p_before = f.P[0][0] + f.P[1][1] + f.P[2][2];
    assert_int_equal(mekf_mag_update(&f, bB, bN, 0.005f, &res), ADCS_OK);
    assert_int_equal(res, MEKF_UPDATE_APPLIED);
    assert_true((f.est_flags & ADCS_EST_FLAGS_MAG_USED) != 0u);
    assert_int_equal(mekf_sun_update(&f, sB, sN, 0.005f, &res), ADCS_OK);
    assert_int_equal(res, MEKF_UPDATE_APPLIED);
    assert_true((f.est_flags & ADCS_EST_FLAGS_SUN_USED) != 0u);
    assert_true(f.P[0][0] + f.P[1][1] + f.P[2][2] < 0.1f * p_before);
    {
        double qe[4], qtd[4] = {1.0, 0.0, 0.0, 0.0};
        to_double_q(f.q_BN, qe);
        assert_true(tt_angle(qtd, qe) < 0.1 * 0.027);
    }
    /* P stays symmetric positive (Joseph form + symmetrisation) */
    {
        int i, j;
        for (i = 0; i < MEKF_N; i++) {
            assert_true(f.P[i][i] > 0.0f);
            for (j = 0; j < MEKF_N; j++) {
                assert_true(f.P[i][j] == f.P[j][i]);
            }
        }
    }
    assert_int_equal(f.n_updates, 2);
}

/* A 30 deg outlier on a 0.5 deg filter is rejected by the chi-square gate and counted. */
static void test_gate_rejects_outlier(void **state)
{
    mekf_t f = make_filter();
    float P[9] = {7.6e-5f, 0, 0, 0, 7.6e-5f, 0, 0, 0, 7.6e-5f};
    float q[4] = {1.0f, 0.0f, 0.0f, 0.0f}, bN[3] = {1.0f, 0.0f, 0.0f};
    float bad[3] = {0.866f, 0.5f, 0.0f}, good[3] = {0.99995f, 0.01f, 0.0f}, qbefore[4];
    float Pbefore;
    mekf_update_result_t res;
    (void)state;
    assert_int_equal(mekf_set_attitude(&f, q, P), ADCS_OK);
    memcpy(qbefore, f.q_BN, sizeof qbefore);
    Pbefore = f.P[1][1];
    assert_int_equal(mekf_mag_update(&f, bad, bN, 0.01f, &res), ADCS_OK);
    assert_int_equal(res, MEKF_UPDATE_GATED);
    assert_int_equal(f.n_gated, 1);
    assert_int_equal(f.consecutive_gated, 1);
    assert_true((f.est_flags & ADCS_EST_FLAGS_MAG_GATED) != 0u);
    assert_true(f.last_nis > f.cfg.gate_chi2);
    assert_memory_equal(qbefore, f.q_BN, sizeof qbefore);
    assert_true(f.P[1][1] == Pbefore);
    /* a sun vector pointing backwards is always an outlier */
    {
        float back[3] = {-1.0f, 0.0f, 0.0f};
        assert_int_equal(mekf_sun_update(&f, back, bN, 0.01f, &res), ADCS_OK);
        assert_int_equal(res, MEKF_UPDATE_GATED);
        assert_true((f.est_flags & ADCS_EST_FLAGS_SUN_GATED) != 0u);
    }
    /* an in-family measurement still passes and clears the run */
    assert_int_equal(mekf_mag_update(&f, good, bN, 0.01f, &res), ADCS_OK);
    assert_int_equal(res, MEKF_UPDATE_APPLIED);
    assert_int_equal(f.consecutive_gated, 0);
    assert_int_equal(f.n_gated, 2);
    /* the gate threshold is the configured one */
    f.cfg.gate_chi2 = 1e9f;
    assert_int_equal(mekf_mag_update(&f, bad, bN, 0.01f, &res), ADCS_OK);
    assert_int_equal(res, MEKF_UPDATE_APPLIED);
}

/* NaN and Inf never enter the state; each rejection is counted. */
static void test_nonfinite_rejected(void **state)
{
    mekf_t f = make_filter();
    mekf_t before;
    float ok[3] = {1.0f, 0.0f, 0.0f}, nan3[3] = {NAN, 0.0f, 0.0f}, inf3[3] = {0.0f, INFINITY, 0.0f};
    mekf_update_result_t res;
    (void)state;
    before = f;
    assert_int_equal(mekf_mag_update(&f, nan3, ok, 0.01f, &res), ADCS_ERR_NONFINITE);
    assert_int_equal(res, MEKF_UPDATE_NONFINITE);
    assert_int_equal(mekf_mag_update(&f, ok, inf3, 0.01f, &res), ADCS_ERR_NONFINITE);
    assert_int_equal(mekf_sun_update(&f, ok, ok, NAN, &res), ADCS_ERR_NONFINITE);
    assert_int_equal(mekf_propagate(&f, nan3, 0.1f), ADCS_ERR_NONFINITE);
    assert_int_equal(mekf_propagate(&f, ok, INFINITY), ADCS_ERR_NONFINITE);
    assert_int_equal(f.n_nonfinite, 5);
    assert_true((f.fault_flags & ADCS_ADCS_FAULT_NONFINITE_INPUT) != 0u);
    assert_memory_equal(before.q_BN, f.q_BN, sizeof f.q_BN);
    assert_memory_equal(before.P, f.P, sizeof f.P);
    assert_memory_equal(before.bias_B_rad_s, f.bias_B_rad_s, sizeof f.bias_B_rad_s);
    mekf_clear_step_flags(&f);
    assert_int_equal(f.fault_flags, 0);
    assert_int_equal(f.n_nonfinite, 5);
}

/* Divergence: a non-finite or oversized P is reset and flagged; a long run
 * of gate rejections resets and asks for re-initialisation. */
static void test_divergence_reset(void **state)
{
    mekf_t f = make_filter();
    float w[3] = {0.0f, 0.0f, 0.0f}, bN[3] = {1.0f, 0.0f, 0.0f}, bad[3] = {0.0f, 1.0f, 0.0f};
    float P[9] = {1e-4f, 0, 0, 0, 1e-4f, 0, 0, 0, 1e-4f}, q[4] = {1, 0, 0, 0};
    int k;
    (void)state;
    /* healthy: no reset */
    assert_int_equal(mekf_check_health(&f), 0);
    /* NaN in P */
    f.P[2][4] = NAN;
    assert_int_equal(mekf_propagate(&f, w, 0.1f), ADCS_OK);
    assert_true((f.fault_flags & ADCS_ADCS_FAULT_DIVERGED) != 0u);
    assert_true((f.est_flags & ADCS_EST_FLAGS_COV_RESET) != 0u);
    assert_int_equal(f.n_resets, 1);
    assert_true(att_all_finite(&f.P[0][0], 36));
    assert_float_equal(f.P[0][0], f.cfg.p0_att_rad * f.cfg.p0_att_rad, 1e-6f);
    assert_float_equal(f.P[2][4], 0.0f, 0.0f);
    /* attitude sigma beyond the bound */
    mekf_clear_step_flags(&f);
    f.P[1][1] = 4.0f * f.cfg.max_att_sigma_rad * f.cfg.max_att_sigma_rad;
    assert_int_equal(mekf_check_health(&f), 1);
    assert_int_equal(f.n_resets, 2);
    /* a negative diagonal */
    f.P[4][4] = -1e-9f;
    assert_int_equal(mekf_check_health(&f), 1);
    assert_int_equal(f.n_resets, 3);
    /* a non-finite attitude is replaced and re-initialisation requested */
    f.q_BN[0] = NAN;
    assert_int_equal(mekf_check_health(&f), 1);
    assert_true(f.reinit_request == 1u);
    assert_true(f.q_BN[0] == 1.0f);
    /* persistent gating: NIS huge for max_consecutive_gated updates */
    assert_int_equal(mekf_set_attitude(&f, q, P), ADCS_OK);
    assert_true(f.reinit_request == 0u);
    mekf_clear_step_flags(&f);
    for (k = 0; k < (int)f.cfg.max_consecutive_gated; k++) {
        mekf_update_result_t res;
        assert_int_equal(f.fault_flags & ADCS_ADCS_FAULT_DIVERGED, 0);
        assert_int_equal(mekf_mag_update(&f, bad, bN, 0.01f, &res), ADCS_OK);
        assert_int_equal(res, MEKF_UPDATE_GATED);
    }
    assert_true((f.fault_flags & ADCS_ADCS_FAULT_DIVERGED) != 0u);
    assert_true(f.reinit_request == 1u);
    assert_int_equal(f.n_resets, 5);
    assert_int_equal(f.consecutive_gated, 0);
    /* a runaway bias estimate */
    assert_int_equal(mekf_set_attitude(&f, q, P), ADCS_OK);
    f.bias_B_rad_s[2] = 2.0f * f.cfg.max_bias_rad_s;
    assert_int_equal(mekf_check_health(&f), 1);
    assert_true(f.bias_B_rad_s[2] == 0.0f);
    assert_true(f.reinit_request == 1u);
}

static void test_argument_errors(void **state)
{
    mekf_t f = make_filter();
    mekf_config_t c;
    float v[3] = {1, 0, 0}, zero[3] = {0, 0, 0}, q[4] = {1, 0, 0, 0};
    float P[9] = {1e-4f, 0, 0, 0, 1e-4f, 0, 0, 0, 1e-4f};
    float Pneg[9] = {1e-4f, 0, 0, 0, -1e-4f, 0, 0, 0, 1e-4f};
    float Pasym[9] = {1e-4f, 5e-5f, 0, 0, 1e-4f, 0, 0, 0, 1e-4f};
    float qz[4] = {0, 0, 0, 0};
    mekf_update_result_t res;
    (void)state;
    mekf_config_default(&c);
    assert_int_equal(mekf_init(NULL, &c), ADCS_ERR_ARG);
    assert_int_equal(mekf_init(&f, NULL), ADCS_ERR_ARG);
    c.gyro_arw_rad_sqrt_s = -1.0f;
    assert_int_equal(mekf_init(&f, &c), ADCS_ERR_RANGE);
    mekf_config_default(&c);
    c.gate_chi2 = NAN;
    assert_int_equal(mekf_init(&f, &c), ADCS_ERR_RANGE);
    mekf_config_default(&c);
    c.max_consecutive_gated = 0u;
    assert_int_equal(mekf_init(&f, &c), ADCS_ERR_RANGE);
    mekf_config_default(&c);
    c.p0_att_rad = 2.0f * c.max_att_sigma_rad;
    assert_int_equal(mekf_init(&f, &c), ADCS_ERR_RANGE);
    f = make_filter();
    assert_int_equal(mekf_set_attitude(NULL, q, P), ADCS_ERR_ARG);
    assert_int_equal(mekf_set_attitude(&f, qz, P), ADCS_ERR_NONFINITE);
    assert_int_equal(mekf_set_attitude(&f, q, Pneg), ADCS_ERR_RANGE);
    assert_int_equal(mekf_set_attitude(&f, q, Pasym), ADCS_ERR_RANGE);
    assert_true(f.initialised == 0u);
    assert_int_equal(mekf_propagate(NULL, v, 0.1f), ADCS_ERR_ARG);
    assert_int_equal(mekf_propagate(&f, v, 0.0f), ADCS_ERR_RANGE);
    assert_int_equal(mekf_propagate(&f, v, -0.1f), ADCS_ERR_RANGE);
    assert_int_equal(mekf_propagate(&f, v, 2.0f * f.cfg.max_dt_s), ADCS_ERR_RANGE);
    assert_int_equal(mekf_mag_update(NULL, v, v, 0.01f, &res), ADCS_ERR_ARG);
    assert_int_equal(mekf_mag_update(&f, NULL, v, 0.01f, &res), ADCS_ERR_ARG);
    assert_int_equal(mekf_mag_update(&f, zero, v, 0.01f, &res), ADCS_ERR_RANGE);
    assert_int_equal(res, MEKF_UPDATE_DEGENERATE);
    assert_int_equal(mekf_mag_update(&f, v, zero, 0.01f, &res), ADCS_ERR_RANGE);
    assert_int_equal(mekf_sun_update(&f, v, v, 0.0f, &res), ADCS_ERR_RANGE);
    assert_int_equal(mekf_sun_update(&f, v, v, 0.01f, NULL), ADCS_OK);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_quat_conventions),
        cmocka_unit_test(test_propagation_sign),
        cmocka_unit_test(test_phi_finite_difference),
        cmocka_unit_test(test_process_noise),
        cmocka_unit_test(test_vector_jacobian_finite_difference),
        cmocka_unit_test(test_update_applies),
        cmocka_unit_test(test_gate_rejects_outlier),
        cmocka_unit_test(test_nonfinite_rejected),
        cmocka_unit_test(test_divergence_reset),
        cmocka_unit_test(test_argument_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
