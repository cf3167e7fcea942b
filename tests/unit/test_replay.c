/*
 * Golden replay (STYLE.md, Tests): a sensor log recorded from the simulator
 * (tests/golden/fw/replay/sensors.csv, written by build/bin/adcs-estimator-eval
 * --record, see tests/golden/fw/replay/README.md) is replayed through
 * adcs_step(); every step's output, printed with 9 significant digits (exact
 * for float32), must equal the committed tests/golden/fw/replay/expected.csv.
 * Any change in the estimator's numbers fails this test until `make
 * replay-golden` has rewritten the expected output and the diff is reviewed.
 *
 * The log's truth (truth.csv) also gives the attitude error of the replayed
 * run, checked against the estimator's accuracy targets (docs/estimator.md "Tests and results": <=
 * 1 deg RMS sunlit, <= 3 deg RMS in eclipse), so a deliberate change cannot quietly make the
 * estimator worse.
 *
 * ADCS_REPLAY_WRITE=1 in the environment writes expected.csv instead of
 * comparing (used by `make replay-golden` only).
 */
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "adcs/messages.h"
#include "adcs/status.h"
#include "../../firmware/adcs.h"

#define REPLAY_DIR "tests/golden/fw/replay/"
#define LINE_MAX_CHARS 1024
#define SENSOR_COLUMNS 24
#define TRUTH_COLUMNS 9
/* Steps after the first TRIAD before the accuracy statistics start [s]. */
#define SETTLE_S 300.0

static const char *const SENSOR_HEADER =
    "t_us,dt_s,mag_x_nT,mag_y_nT,mag_z_nT,gyro_x_rad_s,gyro_y_rad_s,gyro_z_rad_s,n_diodes,"
    "i1_uA,i2_uA,i3_uA,i4_uA,i5_uA,i6_uA,i7_uA,i8_uA,diode_valid_mask,gps_x_m,gps_y_m,gps_z_m,"
    "valid,fault,coil_on";

static const char *const TRUTH_HEADER =
    "t_us,q_w,q_x,q_y,q_z,bias_x_rad_s,bias_y_rad_s,bias_z_rad_s,sunlit";

static const char *const EXPECTED_HEADER =
    "t_us,step,q_w,q_x,q_y,q_z,omega_x,omega_y,omega_z,bias_x,bias_y,bias_z,p1,p2,p3,p4,p5,p6,"
    "sun_x,sun_y,sun_z,est,fault,sensor_rejected,innov_rejected";

/* Split a CSV line in place; returns the number of fields (at most max). */
static int split(char *line, char **fields, int max)
{
    int n = 0;
    char *p = line;
    line[strcspn(line, "\r\n")] = '\0';
    while (n < max) {
        fields[n++] = p;
        p = strchr(p, ',');
        if (p == NULL) {
            break;
        }
        *p++ = '\0';
    }
    return n;
}

static double num(const char *s, const char *file, int line, int col)
{
    char *end = NULL;
    double v = strtod(s, &end);
    if (end == s || *end != '\0') {
        fail_msg("%s:%d: column %d: '%s' is not a number", file, line, col + 1, s);
    }
    return v;
}

/* One sensor-log row into the step's input. */
static void parse_sensor_row(char **f, int line, adcs_input_t *in)
{
    const char *file = REPLAY_DIR "sensors.csv";
    adcs_sensor_packet_t *p = &in->sensors;
    int i;
    memset(in, 0, sizeof *in);
    p->t_us = (uint64_t)strtoull(f[0], NULL, 10);
    in->dt_s = (float)num(f[1], file, line, 1);
    for (i = 0; i < 3; i++) {
        p->mag_B_nT[i] = (float)num(f[2 + i], file, line, 2 + i);
        p->gyro_B_rad_s[i] = (float)num(f[5 + i], file, line, 5 + i);
        p->gps_r_E_m[i] = (float)num(f[18 + i], file, line, 18 + i);
    }
    p->n_diodes = (uint8_t)num(f[8], file, line, 8);
    for (i = 0; i < 8; i++) {
        p->diode_current_uA[i] = (float)num(f[9 + i], file, line, 9 + i);
    }
    p->diode_valid_mask = (uint8_t)num(f[17], file, line, 17);
    p->valid = (uint8_t)num(f[21], file, line, 21);
    p->fault = (uint8_t)num(f[22], file, line, 22);
    p->coil_on = num(f[23], file, line, 23) != 0.0;
}

static void format_output(const adcs_output_t *out, char *buf, size_t size)
{
    const adcs_telemetry_t *t = &out->telemetry;
    snprintf(buf, size,
             "%llu,%lu,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,"
             "%.9g,%.9g,%.9g,%.9g,%.9g,%u,%u,%lu,%lu",
             (unsigned long long)t->t_us, (unsigned long)t->step, (double)t->q_BN[0],
             (double)t->q_BN[1], (double)t->q_BN[2], (double)t->q_BN[3],
             (double)t->omega_BN_B_rad_s[0], (double)t->omega_BN_B_rad_s[1],
             (double)t->omega_BN_B_rad_s[2], (double)t->gyro_bias_B_rad_s[0],
             (double)t->gyro_bias_B_rad_s[1], (double)t->gyro_bias_B_rad_s[2],
             (double)t->cov_diag[0], (double)t->cov_diag[1], (double)t->cov_diag[2],
             (double)t->cov_diag[3], (double)t->cov_diag[4], (double)t->cov_diag[5],
             (double)t->sun_B[0], (double)t->sun_B[1], (double)t->sun_B[2], (unsigned)t->est,
             (unsigned)t->fault, (unsigned long)t->sensor_rejected,
             (unsigned long)t->innov_rejected);
}

/* Angle between the truth q and the estimate (both scalar first) [deg]. */
static double angle_deg(const double qt[4], const float qe[4])
{
    double d = 0.0;
    int i;
    for (i = 0; i < 4; i++) {
        d += qt[i] * (double)qe[i];
    }
    d = fabs(d);
    if (d > 1.0) {
        d = 1.0;
    }
    return 2.0 * acos(d) * (180.0 / 3.14159265358979323846);
}

static FILE *open_checked(const char *path, const char *mode)
{
    FILE *f = fopen(path, mode);
    if (f == NULL) {
        fail_msg("cannot open %s (run from the repository root; `make replay-golden` records it)",
                 path);
    }
    return f;
}

static void expect_header(FILE *f, const char *path, const char *header)
{
    char line[LINE_MAX_CHARS];
    assert_non_null(fgets(line, sizeof line, f));
    line[strcspn(line, "\r\n")] = '\0';
    if (strcmp(line, header) != 0) {
        fail_msg("%s:1: header is '%s', expected '%s'", path, line, header);
    }
}

static void test_replay(void **state)
{
    const int write_mode = getenv("ADCS_REPLAY_WRITE") != NULL;
    FILE *fs = open_checked(REPLAY_DIR "sensors.csv", "r");
    FILE *ft = open_checked(REPLAY_DIR "truth.csv", "r");
    FILE *fe = open_checked(REPLAY_DIR "expected.csv", write_mode ? "w" : "r");
    char line[LINE_MAX_CHARS], tline[LINE_MAX_CHARS], eline[LINE_MAX_CHARS];
    char got[LINE_MAX_CHARS];
    char *f[SENSOR_COLUMNS + 1], *tf[TRUTH_COLUMNS + 1];
    adcs_config_t cfg;
    adcs_t adcs;
    adcs_input_t in;
    adcs_output_t out;
    int lineno = 1, steps = 0, n_sun = 0, n_ecl = 0;
    double sum_sun = 0.0, sum_ecl = 0.0, t_init = -1.0, t0 = -1.0;
    (void)state;

    expect_header(fs, REPLAY_DIR "sensors.csv", SENSOR_HEADER);
    expect_header(ft, REPLAY_DIR "truth.csv", TRUTH_HEADER);
    if (write_mode) {
        fprintf(fe, "%s\n", EXPECTED_HEADER);
    } else {
        expect_header(fe, REPLAY_DIR "expected.csv", EXPECTED_HEADER);
    }
    adcs_config_default(&cfg);
    /* The log is from adcs-sim estimate (calibrated sensors, no albedo), which runs the
     * firmware with its albedo model off (estimator_eval.cpp); replay it the same way. */
    cfg.albedo_model = 0u;
    assert_int_equal(adcs_init(&adcs, &cfg), ADCS_OK);

    while (fgets(line, sizeof line, fs) != NULL) {
        double qt[4], t_s;
        int i;
        lineno++;
        if (split(line, f, SENSOR_COLUMNS + 1) != SENSOR_COLUMNS) {
            fail_msg("%ssensors.csv:%d: expected %d columns", REPLAY_DIR, lineno, SENSOR_COLUMNS);
        }
        if (fgets(tline, sizeof tline, ft) == NULL ||
            split(tline, tf, TRUTH_COLUMNS + 1) != TRUTH_COLUMNS || strcmp(tf[0], f[0]) != 0) {
            fail_msg("%struth.csv:%d: missing or not at t_us %s", REPLAY_DIR, lineno, f[0]);
        }
        parse_sensor_row(f, lineno, &in);
        assert_int_equal(adcs_step(&adcs, &in, &out), ADCS_OK);
        format_output(&out, got, sizeof got);
        if (write_mode) {
            fprintf(fe, "%s\n", got);
        } else {
            if (fgets(eline, sizeof eline, fe) == NULL) {
                fail_msg("%sexpected.csv ends before line %d", REPLAY_DIR, lineno);
            }
            eline[strcspn(eline, "\r\n")] = '\0';
            if (strcmp(eline, got) != 0) {
                fail_msg(
                    "%sexpected.csv:%d differs from the replayed step:\n  expected %s\n  got      "
                    "%s",
                    REPLAY_DIR, lineno, eline, got);
            }
        }
        steps++;
        t_s = (double)in.sensors.t_us * 1e-6;
        if (t0 < 0.0) {
            t0 = t_s;
        }
        if ((out.telemetry.est & ADCS_EST_FLAGS_INITIALISED) == 0u) {
            continue;
        }
        if (t_init < 0.0) {
            t_init = t_s;
        }
        if (t_s - t_init < SETTLE_S) {
            continue;
        }
        for (i = 0; i < 4; i++) {
            qt[i] = num(tf[1 + i], REPLAY_DIR "truth.csv", lineno, 1 + i);
        }
        if (num(tf[8], REPLAY_DIR "truth.csv", lineno, 8) != 0.0) {
            double e = angle_deg(qt, out.telemetry.q_BN);
            sum_sun += e * e;
            n_sun++;
        } else {
            double e = angle_deg(qt, out.telemetry.q_BN);
            sum_ecl += e * e;
            n_ecl++;
        }
    }
    if (!write_mode) {
        assert_null(fgets(eline, sizeof eline, fe)); /* no extra expected rows */
    }
    fclose(fs);
    fclose(ft);
    fclose(fe);
    assert_true(steps > 0);
    assert_true(t_init >= 0.0);
    assert_true(n_sun > 0);
    assert_true(n_ecl > 0);
    printf("replay: %d steps (%.0f s), first TRIAD at %.1f s; after %.0f s settling: RMS attitude "
           "error sunlit %.3f deg (%d steps), eclipse %.3f deg (%d steps)%s\n",
           steps, (double)steps > 0 ? (double)in.sensors.t_us * 1e-6 - t0 : 0.0, t_init - t0,
           SETTLE_S, sqrt(sum_sun / n_sun), n_sun, sqrt(sum_ecl / n_ecl), n_ecl,
           write_mode ? " [expected.csv written]" : "");
    assert_true(sqrt(sum_sun / n_sun) <= 1.0);
    assert_true(sqrt(sum_ecl / n_ecl) <= 3.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_replay),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
