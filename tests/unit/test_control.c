/*
 * The magnetorquer controllers (firmware/control/): saturation keeps the
 * direction, the projection gives exactly the perpendicular torque, B-cross
 * and B-dot dipoles and gain, the filtered derivative, the pointing errors'
 * signs (a rigid body driven by the ideal torque converges), the
 * anti-windup of the integral, and nadir pointing with the default gains in a
 * model with a rotating dipole field and the gravity gradient (from the state
 * in which closed-loop seed 7 was caught in a limit cycle).
 */
#include <math.h>

#include "test_support.h"

#include "adcs/status.h"
#include "../../firmware/control/bcross.h"
#include "../../firmware/control/bdot.h"
#include "../../firmware/control/dipole_est.h"
#include "../../firmware/control/mtq.h"
#include "../../firmware/control/nadir_point.h"
#include "../../firmware/control/sun_point.h"
#include "../../firmware/math/att_math.h"
#include "../../firmware/adcs.h"

static const float M_MAX[3] = {0.1f, 0.1f, 0.1f};

static void test_saturation_keeps_direction(void **state)
{
    const float m[3] = {0.3f, -0.05f, 0.12f}, lim[3] = {0.1f, 0.1f, 0.2f};
    const float small[3] = {0.01f, -0.02f, 0.03f};
    const float bad[3] = {NAN, 0.0f, 0.0f};
    float out[3];
    (void)state;
    assert_int_equal(mtq_saturate(m, lim, out), 1);
    assert_true(fabsf(out[0] - 0.1f) < 1e-7f);
    assert_true(fabsf(out[1] / out[0] - m[1] / m[0]) < 1e-6f);
    assert_true(fabsf(out[2] / out[0] - m[2] / m[0]) < 1e-6f);
    assert_int_equal(mtq_saturate(small, lim, out), 0);
    assert_true(out[0] == small[0] && out[1] == small[1] && out[2] == small[2]);
    assert_int_equal(mtq_saturate(bad, lim, out), 1);
    assert_true(out[0] == 0.0f && out[1] == 0.0f && out[2] == 0.0f);
}

static void test_projection(void **state)
{
    const float b[3] = {20000.0f, -15000.0f, 30000.0f}, tau[3] = {1e-6f, 2e-6f, -0.5e-6f};
    float m[3], b_T[3], t[3], bu[3];
    int i;
    (void)state;
    assert_int_equal(mtq_project(b, tau, m), 0);
    for (i = 0; i < 3; i++) {
        b_T[i] = b[i] * 1e-9f;
    }
    att_cross3(m, b_T, t); /* m x B = tau - (tau.b) b */
    assert_int_equal(att_unit3(b, bu), 0);
    for (i = 0; i < 3; i++) {
        const float want = tau[i] - att_dot3(tau, bu) * bu[i];
        assert_true(fabsf(t[i] - want) < 1e-9f);
    }
    assert_true(fabsf(att_dot3(m, b)) < 1e-6f * att_norm3(m) * att_norm3(b));
    {
        const float weak[3] = {10.0f, 0.0f, 0.0f};
        assert_int_equal(mtq_project(weak, tau, m), -1);
        assert_true(m[0] == 0.0f && m[1] == 0.0f && m[2] == 0.0f);
    }
}

static void test_bcross(void **state)
{
    const float w[3] = {0.01f, -0.02f, 0.005f}, b[3] = {25000.0f, 10000.0f, -30000.0f};
    float m[3], t[3], b_T[3], n, k;
    int i;
    (void)state;
    /* k* = 2 n (1 + sin xi) Jmin for 450 km, xi = 51.6 deg, Jmin = 0.003333 */
    n = bcross_mean_motion(6828137.0f);
    assert_true(fabsf(n - 1.1188e-3f) < 1e-6f);
    k = bcross_gain_avanzini(n, 51.6f * 0.01745329252f, 0.003333f);
    assert_true(fabsf(k - 2.0f * n * (1.0f + sinf(0.9006f)) * 0.003333f) < 1e-9f);
    assert_int_equal(bcross_command(k, w, b, M_MAX, m), 0);
    for (i = 0; i < 3; i++) {
        b_T[i] = b[i] * 1e-9f;
    }
    att_cross3(m, b_T, t);
    /* torque = -k (w - (w.b) b): opposes the perpendicular rate */
    assert_true(att_dot3(t, w) < 0.0f);
    {
        float bu[3], wp[3];
        ADCS_IGNORE_STATUS(att_unit3(b, bu));
        for (i = 0; i < 3; i++) {
            wp[i] = w[i] - att_dot3(w, bu) * bu[i];
            assert_true(fabsf(t[i] + k * wp[i]) < 1e-3f * k * att_norm3(wp));
        }
    }
    /* a large rate saturates, keeping the direction */
    {
        const float fast[3] = {1.0f, -2.0f, 0.5f};
        float ms[3], mu[3];
        assert_int_equal(bcross_command(k, fast, b, M_MAX, ms), 1);
        assert_int_equal(bcross_command(k, fast, b, (const float[3]){1e3f, 1e3f, 1e3f}, mu), 0);
        for (i = 0; i < 3; i++) {
            assert_true(fabsf(ms[i]) <= 0.1f + 1e-7f);
            assert_true(fabsf(ms[i] * mu[0] - mu[i] * ms[0]) < 1e-6f * fabsf(mu[0]));
        }
    }
    assert_int_equal(bcross_command(k, w, (const float[3]){0.0f, 0.0f, 1.0f}, M_MAX, m), -1);
}

/* B-dot on the field seen by a body turning at w about z: dB/dt = -w x B. */
static void test_bdot_filtered_derivative(void **state)
{
    bdot_t d;
    bdot_config_t c = {1.0e-5f, 0.0f, 10.0f, {0.1f, 0.1f, 0.1f}};
    const float wz = 0.02f; /* rad/s */
    float m[3], b[3];
    int k;
    (void)state;
    assert_int_equal(bdot_init(&d, &c), ADCS_OK);
    for (k = 0; k < 20; k++) {
        const float a = -wz * (float)k; /* B_B turns by -w t */
        b[0] = 30000.0f * cosf(a);
        b[1] = 30000.0f * sinf(a);
        b[2] = 10000.0f;
        assert_int_equal(bdot_step(&d, b, 1.0f, m), ADCS_OK);
        if (k == 0) {
            assert_true(m[0] == 0.0f && m[1] == 0.0f && m[2] == 0.0f); /* no derivative yet */
        }
    }
    /* the finite difference (no filter) is the exact chord derivative: |dB/dt| = 2 |B| sin(wh/2)
     * / h, and the dipole is -(k / |B|^2) dB/dt, perpendicular to z */
    {
        const float dmag = 2.0f * 30000.0f * sinf(wz * 0.5f);
        const float bb = 30000.0f * 30000.0f + 10000.0f * 10000.0f;
        assert_true(fabsf(att_norm3(d.dbdt_nT_s) - dmag) < 1e-3f * dmag);
        assert_true(fabsf(att_norm3(m) - 1.0e-5f * 1.0e9f * dmag / bb) < 1e-3f * att_norm3(m));
        assert_true(fabsf(m[2]) < 1e-6f);
    }
    /* with a 5 s filter a step in the field is smoothed: the first derivative after it is
     * (1 - exp(-1/5)) of the raw one */
    c.tau_filter_s = 5.0f;
    assert_int_equal(bdot_init(&d, &c), ADCS_OK);
    b[0] = 30000.0f;
    b[1] = 0.0f;
    b[2] = 0.0f;
    ADCS_IGNORE_STATUS(bdot_step(&d, b, 1.0f, m));
    ADCS_IGNORE_STATUS(bdot_step(&d, b, 1.0f, m)); /* derivative 0 */
    b[1] = 1000.0f;
    ADCS_IGNORE_STATUS(bdot_step(&d, b, 1.0f, m));
    assert_true(fabsf(d.dbdt_nT_s[1] - 1000.0f * (1.0f - expf(-0.2f))) < 0.1f);
    /* a missing sample (coils on) is skipped: the next difference spans 2 s */
    ADCS_IGNORE_STATUS(bdot_step(&d, NULL, 1.0f, m));
    assert_true(d.since_prev_s == 1.0f);
    /* a gap beyond max_gap_s restarts the filter */
    for (k = 0; k < 11; k++) {
        ADCS_IGNORE_STATUS(bdot_step(&d, NULL, 1.0f, m));
    }
    assert_int_equal(d.have_deriv, 0u);
    assert_int_equal(bdot_step(&d, b, -1.0f, m), ADCS_ERR_RANGE);
    c.max_gap_s = 0.0f;
    assert_int_equal(bdot_init(&d, &c), ADCS_ERR_RANGE);
}

/* Rigid body under the pointing law's ideal (unprojected) torque: checks the error signs. */
static void quat_step(float q[4], const float w[3], float dt)
{
    float dq[4] = {1.0f, -0.5f * w[0] * dt, -0.5f * w[1] * dt, -0.5f * w[2] * dt}, o[4];
    att_quat_mul(dq, q, o);
    memcpy(q, o, sizeof o);
    ADCS_IGNORE_STATUS(att_quat_normalize(q));
}

static void body_step(float q[4], float w[3], const float tau[3], float dt)
{
    const float J[3] = {0.006512f, 0.006512f, 0.003333f};
    float jw[3] = {J[0] * w[0], J[1] * w[1], J[2] * w[2]}, g[3];
    int i;
    att_cross3(w, jw, g);
    for (i = 0; i < 3; i++) {
        w[i] += dt * (tau[i] - g[i]) / J[i];
    }
    quat_step(q, w, dt);
}

static void test_sun_point_sign(void **state)
{
    point_pd_t pd;
    const point_pd_config_t c = {2.6e-6f, 1.8e-4f, 0.0f, 0.2f, 10.0f, {10.0f, 10.0f, 10.0f}};
    float q[4] = {0.8f, 0.2f, 0.5f, 0.1f}, w[3] = {0.0f, 0.0f, 0.0f}, m[3], ang = 0.0f;
    const float sun_N[3] = {0.3f, -0.9f, 0.2f}, face[3] = {1.0f, 0.0f, 0.0f};
    const float b[3] = {0.0f, 0.0f, 30000.0f};
    int k;
    (void)state;
    ADCS_IGNORE_STATUS(att_quat_normalize(q));
    assert_int_equal(point_pd_init(&pd, &c), ADCS_OK);
    for (k = 0; k < 3000; k++) {
        assert_int_equal(sun_point_step(&pd, q, w, sun_N, face, b, 1.0f, m, &ang), ADCS_OK);
        body_step(q, w, pd.tau_cmd_Nm, 1.0f);
    }
    assert_true(ang < 0.01f);
    /* the error of the opposite face is a half turn about an axis perpendicular to it */
    {
        float e[3];
        const float anti[3] = {-1.0f, 0.0f, 0.0f};
        assert_int_equal(sun_point_error(face, anti, e), 0);
        assert_true(fabsf(att_norm3(e) - 3.14159265f) < 1e-5f && fabsf(e[0]) < 1e-6f);
        assert_int_equal(sun_point_error(face, (const float[3]){0.0f, 0.0f, 0.0f}, e), -1);
    }
}

static void test_nadir_point_sign(void **state)
{
    point_pd_t pd;
    const point_pd_config_t c = {2.6e-6f, 1.8e-4f, 0.0f, 0.2f, 10.0f, {10.0f, 10.0f, 10.0f}};
    float q[4] = {0.6f, -0.3f, 0.5f, 0.4f}, w[3] = {0.0f, 0.0f, 0.0f}, m[3], ang = 0.0f;
    const float nf[3] = {0.0f, 0.0f, 1.0f}, yf[3] = {0.0f, -1.0f, 0.0f};
    const float inc = 0.9f, n = 1.1e-3f, b[3] = {0.0f, 0.0f, 30000.0f};
    const float h[3] = {0.0f, -sinf(inc), cosf(inc)};
    float q_TN[4], w_TN[3], e[3], we[3];
    int k;
    (void)state;
    ADCS_IGNORE_STATUS(att_quat_normalize(q));
    assert_int_equal(point_pd_init(&pd, &c), ADCS_OK);
    for (k = 0; k < 4000; k++) {
        const float u = n * (float)k;
        const float r[3] = {7.0e6f * cosf(u), 7.0e6f * sinf(u) * cosf(inc),
                            7.0e6f * sinf(u) * sinf(inc)};
        assert_int_equal(nadir_point_step(&pd, q, w, r, h, n, nf, yf, b, 1.0f, m, &ang), ADCS_OK);
        body_step(q, w, pd.tau_cmd_Nm, 1.0f);
        if (k == 3999) {
            /* on target: errors vanish, the body turns at the orbit rate about -Y */
            assert_int_equal(nadir_target(r, h, n, nf, yf, q_TN, w_TN), 0);
            nadir_point_error(q, w, q_TN, w_TN, e, we);
            assert_true(att_norm3(e) < 2e-3f);
            assert_true(att_norm3(we) < 1e-5f);
            assert_true(fabsf(w[1] + n) < 1e-5f);
        }
    }
    assert_true(ang < 2e-3f);
    assert_int_equal(nadir_target((const float[3]){7e6f, 0.0f, 0.0f},
                                  (const float[3]){1.0f, 0.0f, 0.0f}, n, nf, yf, q_TN, w_TN),
                     -1); /* h parallel to r */
}

static void test_anti_windup(void **state)
{
    point_pd_t pd;
    point_pd_config_t c = {1e-6f, 0.0f, 1e-7f, 0.5f, 5.0f, {0.1f, 0.1f, 0.1f}};
    const float b[3] = {0.0f, 0.0f, 30000.0f}, zero[3] = {0.0f, 0.0f, 0.0f};
    const float e_small[3] = {0.1f, 0.0f, 0.0f}, e_big[3] = {1.0f, 0.0f, 0.0f};
    float m[3];
    int k;
    (void)state;
    assert_int_equal(point_pd_init(&pd, &c), ADCS_OK);
    /* integrates inside the zone, clamped at integ_max */
    for (k = 0; k < 100; k++) {
        assert_int_equal(point_pd_step(&pd, e_small, zero, b, 1.0f, m), ADCS_OK);
    }
    assert_true(fabsf(pd.integ_rad_s[0] - 5.0f) < 1e-6f);
    /* outside the zone: frozen */
    point_pd_reset(&pd);
    ADCS_IGNORE_STATUS(point_pd_step(&pd, e_big, zero, b, 1.0f, m));
    assert_true(pd.integ_rad_s[0] == 0.0f);
    /* saturated: frozen on the next step */
    c.kp_Nm_rad = 1.0f;
    assert_int_equal(point_pd_init(&pd, &c), ADCS_OK);
    ADCS_IGNORE_STATUS(point_pd_step(&pd, e_small, zero, b, 1.0f, m));
    assert_int_equal(pd.saturated, 1u);
    {
        const float before = pd.integ_rad_s[0];
        ADCS_IGNORE_STATUS(point_pd_step(&pd, e_small, zero, b, 1.0f, m));
        assert_true(pd.integ_rad_s[0] == before);
    }
    assert_int_equal(point_pd_step(&pd, (const float[3]){NAN, 0.0f, 0.0f}, zero, b, 1.0f, m),
                     ADCS_ERR_NONFINITE);
    c.kd_Nms_rad = -1.0f;
    assert_int_equal(point_pd_init(&pd, &c), ADCS_ERR_RANGE);
}

/* The default sun-pointing law holds no stale-integral offset: an integral built up inside
 * its zone (400 rad s, e.g. 0.1 rad for 4000 s), frozen once the error is outside it, would
 * balance Kp e at |e| = Ki 400 / Kp (15 deg with the former Ki = 2e-11, 14.1 deg measured here;
 * outside the 10 deg zone, where it is never integrated back). From 20 deg at rest, ideal torque.
 */
static void test_sun_point_default_no_stale_offset(void **state)
{
    adcs_config_t cfg;
    point_pd_t pd;
    float q[4] = {1.0f, 0.0f, 0.0f, 0.0f}, w[3] = {0.0f, 0.0f, 0.0f}, m[3], ang = 1.0f;
    const float face[3] = {1.0f, 0.0f, 0.0f}, b[3] = {0.0f, 0.0f, 30000.0f};
    const float th = 20.0f * 0.01745329252f, sun_N[3] = {cosf(th), sinf(th), 0.0f};
    int k;
    (void)state;
    adcs_config_default(&cfg);
    assert_int_equal(point_pd_init(&pd, &cfg.ctrl.pd), ADCS_OK);
    pd.integ_rad_s[2] = 400.0f; /* about the error axis, face x sun = +Z */
    for (k = 0; k < 8000; k++) {
        assert_int_equal(sun_point_step(&pd, q, w, sun_N, face, b, 1.0f, m, &ang), ADCS_OK);
        body_step(q, w, pd.tau_cmd_Nm, 1.0f);
    }
    print_message("sun face from 20 deg with a frozen integral of 400 rad s: %.2f deg\n",
                  (double)(ang / 0.01745329252f));
    assert_true(ang < 0.5f * 0.01745329252f);
}

/* The residual-dipole estimator recovers a dipole from the rate history of a rigid body
 * turning slowly in a field that rotates (coils off, gravity gradient given as zero). */
static void test_dipole_estimate(void **state)
{
    const float J[3] = {0.006512f, 0.006512f, 0.003333f}, m_res[3] = {1e-3f, -1e-3f, 2e-3f};
    const float zero[3] = {0.0f, 0.0f, 0.0f};
    float q[4] = {1.0f, 0.0f, 0.0f, 0.0f}, w[3] = {0.002f, -0.001f, 0.003f}, m[3];
    dipole_est_t d;
    int k, s;
    (void)state;
    dipole_est_reset(&d, 60.0f);
    assert_int_equal(dipole_est_solve(&d, 20u, m), -1); /* nothing yet */
    for (k = 0; k < 4000; k++) {
        const float a = 2.2e-3f * (float)k,
                    b_N[3] = {30000.0f * cosf(a), 20000.0f * sinf(a), 25000.0f * cosf(0.7f * a)};
        float b_B[3], b_T[3], tau[3];
        att_quat_rotate(q, b_N, b_B);
        dipole_est_step(&d, J, w, b_B, zero, 1.0f);
        for (s = 0; s < 10; s++) { /* the truth over the next second */
            int i;
            att_quat_rotate(q, b_N, b_B);
            for (i = 0; i < 3; i++) {
                b_T[i] = b_B[i] * 1e-9f;
            }
            att_cross3(m_res, b_T, tau);
            body_step(q, w, tau, 0.1f);
        }
    }
    assert_true(d.n_windows >= 60u);
    assert_int_equal(dipole_est_solve(&d, 20u, m), 0);
    for (k = 0; k < 3; k++) {
        assert_true(fabsf(m[k] - m_res[k]) < 5e-5f); /* 2.5 % of the largest component */
    }
    /* an aborted window adds nothing */
    {
        const uint16_t n = d.n_windows;
        dipole_est_abort_window(&d);
        dipole_est_step(&d, J, w, (const float[3]){NAN, 0.0f, 0.0f}, zero, 1.0f);
        assert_int_equal(d.open, 0u);
        assert_int_equal(d.n_windows, n);
    }
}

/*
 * Nadir pointing with the firmware's default gains and gravity-gradient feedforward share
 * (nadir_gg_share), the projected dipole (saturated at 0.1 A m^2) acting through m x B: a
 * rigid body (the PyCubed inertia) in a circular 450 km, 51.6 deg orbit, with the gravity
 * gradient 3 mu/r^3 (u x J u) and the field of a dipole tilted by 9.4 deg that turns with the
 * Earth, 30 000 nT at the equator on the surface. Start: the state in which NADIR_POINT began
 * its PID in the closed-loop evaluation of seed 7 (adcs-sim estimate --closed-loop --seed 7
 * --point nadir, loop.csv at 16 847 s): 169.7 deg from the LVLH frame, rotation still to make
 * (-149.0, 46.3, -66.8) deg, body rate relative to LVLH (-0.0842, -0.0273, -0.0398) deg/s.
 * With the earlier gains (Kp 1e-8, Kd 1.1e-5) this model is caught in a roll/yaw limit cycle
 * (nadir error mean 48 deg over the last two orbits, as the closed loop's 44.8 deg); the
 * pointing must settle within five orbits.
 */
#define NP_MU 3.986004415e14f
#define NP_R 6828137.0f

typedef struct {
    float u0_rad, lon0_rad; /* argument of latitude and dipole longitude at t = 0 */
} np_orbit_t;

static void np_position(const np_orbit_t *o, float t, float r[3], float h[3])
{
    const float inc = 51.6f * 0.01745329252f, n = sqrtf(NP_MU / (NP_R * NP_R * NP_R));
    const float u = o->u0_rad + n * t;
    r[0] = NP_R * cosf(u);
    r[1] = NP_R * sinf(u) * cosf(inc);
    r[2] = NP_R * sinf(u) * sinf(inc);
    h[0] = 0.0f;
    h[1] = -sinf(inc);
    h[2] = cosf(inc);
}

static void np_field_N_nT(const np_orbit_t *o, float t, const float r[3], float b[3])
{
    const float tilt = 9.4f * 0.01745329252f, a = o->lon0_rad + 7.2921159e-5f * t;
    const float m[3] = {sinf(tilt) * cosf(a), sinf(tilt) * sinf(a), -cosf(tilt)};
    const float rn = att_norm3(r), s = 6378137.0f / rn;
    const float b0 = 30000.0f * s * s * s, mr = att_dot3(m, r) / rn;
    int i;
    for (i = 0; i < 3; i++) {
        b[i] = b0 * (3.0f * mr * r[i] / rn - m[i]);
    }
}

/* Gravity-gradient torque [N m] at q for the position r. */
static void np_gg(const float q[4], const float r[3], const float J[3], float tau[3])
{
    float u[3], ju[3];
    const float rn = att_norm3(r), k = 3.0f * NP_MU / (rn * rn * rn);
    int i;
    att_quat_rotate(q, r, u);
    for (i = 0; i < 3; i++) {
        u[i] /= rn;
        ju[i] = J[i] * u[i];
    }
    att_cross3(u, ju, tau);
    for (i = 0; i < 3; i++) {
        tau[i] *= k;
    }
}

/* State derivative: q' = -1/2 [0, w] (x) q (v_B = R(q) v_N), J w' = tau - w x J w. */
static void np_deriv(const np_orbit_t *o, float t, const float x[7], const float m[3],
                     const float J[3], float dx[7])
{
    const float w4[4] = {0.0f, x[4], x[5], x[6]};
    float q[4] = {x[0], x[1], x[2], x[3]}, r[3], h[3], b_N[3], b_B[3], tau[3], gg[3], jw[3], g[3],
          dq[4];
    int i;
    np_position(o, t, r, h);
    np_field_N_nT(o, t, r, b_N);
    att_quat_rotate(q, b_N, b_B);
    for (i = 0; i < 3; i++) {
        b_B[i] *= 1e-9f;
        jw[i] = J[i] * x[4 + i];
    }
    att_cross3(m, b_B, tau);
    np_gg(q, r, J, gg);
    att_cross3(&x[4], jw, g);
    att_quat_mul(w4, q, dq);
    for (i = 0; i < 4; i++) {
        dx[i] = -0.5f * dq[i];
    }
    for (i = 0; i < 3; i++) {
        dx[4 + i] = (tau[i] + gg[i] - g[i]) / J[i];
    }
}

/* Runs n_orbits from the LVLH-relative state (e0_deg, w0_deg_s) with the default nadir gains
 * (kp, kd < 0) or the given ones; returns the RMS [deg] of the nadir-face error over the last
 * two orbits, *max_deg its largest value there. */
static float np_run(const np_orbit_t *o, const float e0_deg[3], const float w0_deg_s[3],
                    float n_orbits, float kp, float kd, float *max_deg)
{
    adcs_config_t cfg;
    point_pd_t pd;
    point_pd_config_t pc;
    const float nf[3] = {0.0f, 0.0f, 1.0f}, yf[3] = {0.0f, -1.0f, 0.0f};
    const float n = sqrtf(NP_MU / (NP_R * NP_R * NP_R)), period = 6.2831853f / n;
    const float t_end = n_orbits * period;
    float x[7], r[3], h[3], q_TN[4], w_TN[3], e[3], q_BT[4], q[4], w_ref[3], th, sum2 = 0.0f;
    long k, count = 0;
    int i;
    adcs_config_default(&cfg);
    pc = cfg.ctrl.pd;
    pc.kp_Nm_rad = (kp < 0.0f) ? cfg.ctrl.nadir_kp_Nm_rad : kp;
    pc.kd_Nms_rad = (kd < 0.0f) ? cfg.ctrl.nadir_kd_Nms_rad : kd;
    pc.ki_Nm_rad_s = cfg.ctrl.nadir_ki_Nm_rad_s;
    assert_int_equal(point_pd_init(&pd, &pc), ADCS_OK);
    np_position(o, 0.0f, r, h);
    assert_int_equal(nadir_target(r, h, n, nf, yf, q_TN, w_TN), 0);
    for (i = 0; i < 3; i++) {
        e[i] = e0_deg[i] * 0.01745329252f;
    }
    th = att_norm3(e);
    q_BT[0] = cosf(0.5f * th);
    for (i = 0; i < 3; i++) {
        q_BT[i + 1] = sinf(0.5f * th) * e[i] / th; /* e = 2 atan2(|v|, w) v / |v| */
    }
    att_quat_mul(q_BT, q_TN, q);
    att_quat_rotate(q, w_TN, w_ref);
    for (i = 0; i < 4; i++) {
        x[i] = q[i];
    }
    for (i = 0; i < 3; i++) {
        x[4 + i] = w0_deg_s[i] * 0.01745329252f + w_ref[i];
    }
    *max_deg = 0.0f;
    for (k = 0; (float)k < t_end; k++) {
        const float t = (float)k;
        float b_N[3], b_B[3], m[3], gg[3], ang = 0.0f, share, k1[7], k2[7], k3[7], k4[7], xt[7];
        for (i = 0; i < 4; i++) {
            q[i] = x[i];
        }
        np_position(o, t, r, h);
        np_field_N_nT(o, t, r, b_N);
        att_quat_rotate(q, b_N, b_B);
        np_gg(q, r, cfg.ctrl.inertia_B_kg_m2, gg);
        share = nadir_gg_share(q, r, nf, cfg.ctrl.inertia_B_kg_m2);
        for (i = 0; i < 3; i++) {
            pd.tau_ff_Nm[i] = -share * gg[i];
        }
        pd.cfg.kp_Nm_rad =
            pc.kp_Nm_rad + share * nadir_gg_stiffness(r, nf, cfg.ctrl.inertia_B_kg_m2);
        assert_int_equal(nadir_point_step(&pd, q, &x[4], r, h, n, nf, yf, b_B, 1.0f, m, &ang),
                         ADCS_OK);
        /* RK4 over the 1 s step with the dipole held */
        np_deriv(o, t, x, m, cfg.ctrl.inertia_B_kg_m2, k1);
        for (i = 0; i < 7; i++) {
            xt[i] = x[i] + 0.5f * k1[i];
        }
        np_deriv(o, t + 0.5f, xt, m, cfg.ctrl.inertia_B_kg_m2, k2);
        for (i = 0; i < 7; i++) {
            xt[i] = x[i] + 0.5f * k2[i];
        }
        np_deriv(o, t + 0.5f, xt, m, cfg.ctrl.inertia_B_kg_m2, k3);
        for (i = 0; i < 7; i++) {
            xt[i] = x[i] + k3[i];
        }
        np_deriv(o, t + 1.0f, xt, m, cfg.ctrl.inertia_B_kg_m2, k4);
        for (i = 0; i < 7; i++) {
            x[i] += (k1[i] + 2.0f * k2[i] + 2.0f * k3[i] + k4[i]) / 6.0f;
        }
        ADCS_IGNORE_STATUS(att_quat_normalize(x));
        if (t > t_end - 2.0f * period) {
            const float d = ang * 57.29577951f;
            sum2 += d * d;
            count++;
            *max_deg = fmaxf(*max_deg, d);
        }
    }
    return sqrtf(sum2 / (float)count);
}

static void test_nadir_settles_from_seed7_entry(void **state)
{
    const np_orbit_t o = {0.0f, 0.0f};
    const float e0[3] = {-148.97f, 46.33f, -66.79f}, w0[3] = {-0.0842f, -0.0273f, -0.0398f};
    float mx, rms;
    (void)state;
    rms = np_run(&o, e0, w0, 7.0f, -1.0f, -1.0f, &mx);
    print_message(
        "nadir from seed 7's entry, last two of seven orbits: RMS %.2f deg, max %.2f deg\n",
        (double)rms, (double)mx);
    assert_true(rms < 2.0f);
    assert_true(mx < 5.0f);
}

/* Started 5 deg from the inverted attitude (the nadir face at zenith, stable for the
 * gravity gradient) at rest in LVLH, with a spring 30 % weaker than the default (Kp 3.5e-9,
 * Kd 1.6e-5; without the feedforward this model stays at 152 deg, as Kp 2.5e-9, Kd 4.4e-5 held
 * seeds 6 and 7 at 163 deg in closed loop): the feedforward above the horizon leaves the law
 * no equilibrium there, and the body turns over. */
static void test_nadir_leaves_inverted_attitude(void **state)
{
    const np_orbit_t o = {1.0f, 2.0f};
    const float e0[3] = {175.0f, 0.0f, 0.0f}, w0[3] = {0.0f, 0.0f, 0.0f};
    const float J[3] = {0.006512f, 0.006512f, 0.003333f}, nf[3] = {0.0f, 0.0f, 1.0f};
    const float r[3] = {NP_R, 0.0f, 0.0f}, id[4] = {1.0f, 0.0f, 0.0f, 0.0f};
    const float zen_z[4] = {0.70710678f, 0.0f, -0.70710678f, 0.0f}; /* R(q) +x_N = +z_B */
    float mx, rms;
    (void)state;
    /* the share: 0 with the face at nadir or on the horizon, 1 at zenith, 1 for a face on an
     * axis that is not of least inertia */
    assert_true(nadir_gg_share(id, (const float[3]){0.0f, 0.0f, -NP_R}, nf, J) == 0.0f);
    assert_true(nadir_gg_share(id, r, nf, J) == 0.0f);
    assert_true(fabsf(nadir_gg_share(zen_z, r, nf, J) - 1.0f) < 1e-6f);
    assert_true(nadir_gg_share(id, r, (const float[3]){1.0f, 0.0f, 0.0f}, J) == 1.0f);
    assert_true(nadir_gg_share(id, r, (const float[3]){0.0f, 0.0f, 0.0f}, J) == 0.0f);
    /* the spring added where it is cancelled: 3 n^2 (Jx - Jz) = 1.19e-8 N m/rad at 450 km; none
     * for a face that is not of least inertia */
    assert_true(fabsf(nadir_gg_stiffness(r, nf, J) - 1.1941e-8f) < 1e-11f);
    assert_true(nadir_gg_stiffness(r, (const float[3]){1.0f, 0.0f, 0.0f}, J) == 0.0f);
    assert_true(nadir_gg_stiffness((const float[3]){1.0f, 0.0f, 0.0f}, nf, J) == 0.0f);
    rms = np_run(&o, e0, w0, 7.0f, 3.5e-9f, 1.6e-5f, &mx);
    print_message(
        "nadir from 175 deg, Kp 3.5e-9, last two of seven orbits: RMS %.2f deg, max %.2f deg\n",
        (double)rms, (double)mx);
    assert_true(rms < 2.0f);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_saturation_keeps_direction),
        cmocka_unit_test(test_projection),
        cmocka_unit_test(test_bcross),
        cmocka_unit_test(test_bdot_filtered_derivative),
        cmocka_unit_test(test_sun_point_sign),
        cmocka_unit_test(test_nadir_point_sign),
        cmocka_unit_test(test_anti_windup),
        cmocka_unit_test(test_sun_point_default_no_stale_offset),
        cmocka_unit_test(test_dipole_estimate),
        cmocka_unit_test(test_nadir_settles_from_seed7_entry),
        cmocka_unit_test(test_nadir_leaves_inverted_attitude),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
