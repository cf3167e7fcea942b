/*
 * Dense float32 helpers of the calibration solvers (linalg.h).
 */
#include "linalg.h"

#include <math.h>

int cal_cholesky(float *a, int n)
{
    int i, j, k;
    if (n < 1 || n > CAL_LINALG_MAX_N) {
        return -1;
    }
    for (j = 0; j < n; j++) {
        float d = a[n * j + j];
        for (k = 0; k < j; k++) {
            d -= a[n * j + k] * a[n * j + k];
        }
        if (!(d > 0.0f) || !isfinite(d)) {
            return -1;
        }
        d = sqrtf(d);
        a[n * j + j] = d;
        for (i = j + 1; i < n; i++) {
            float s = a[n * i + j];
            for (k = 0; k < j; k++) {
                s -= a[n * i + k] * a[n * j + k];
            }
            a[n * i + j] = s / d;
        }
    }
    /* Zero the strict upper triangle so the factor can be read as a full matrix. */
    for (i = 0; i < n; i++) {
        for (j = i + 1; j < n; j++) {
            a[n * i + j] = 0.0f;
        }
    }
    return 0;
}

void cal_cholesky_solve(const float *l, int n, const float *b, float *x)
{
    int i, k;
    for (i = 0; i < n; i++) {
        float s = b[i];
        for (k = 0; k < i; k++) {
            s -= l[n * i + k] * x[k];
        }
        x[i] = s / l[n * i + i];
    }
    for (i = n - 1; i >= 0; i--) {
        float s = x[i];
        for (k = i + 1; k < n; k++) {
            s -= l[n * k + i] * x[k];
        }
        x[i] = s / l[n * i + i];
    }
}

int cal_sym_eigenvalues(float *a, int n, float *eig)
{
    int sweep, p, q, k;
    if (n < 1 || n > CAL_LINALG_MAX_N) {
        return -1;
    }
    for (p = 0; p < n * n; p++) {
        if (!isfinite(a[p])) {
            return -1;
        }
    }
    for (sweep = 0; sweep < 60; sweep++) {
        float off = 0.0f, diag = 0.0f;
        for (p = 0; p < n; p++) {
            diag += a[n * p + p] * a[n * p + p];
            for (q = p + 1; q < n; q++) {
                off += a[n * p + q] * a[n * p + q];
            }
        }
        if (off <= 1e-14f * diag || off == 0.0f) {
            break;
        }
        for (p = 0; p < n - 1; p++) {
            for (q = p + 1; q < n; q++) {
                float apq = a[n * p + q];
                float theta, t, c, s;
                if (fabsf(apq) < 1e-30f) {
                    continue;
                }
                /* Symmetric Schur 2x2 (Golub & Van Loan 2013, alg. 8.5.1). */
                theta = (a[n * q + q] - a[n * p + p]) / (2.0f * apq);
                t = (theta >= 0.0f ? 1.0f : -1.0f) / (fabsf(theta) + sqrtf(theta * theta + 1.0f));
                c = 1.0f / sqrtf(t * t + 1.0f);
                s = t * c;
                for (k = 0; k < n; k++) {
                    float akp = a[n * k + p], akq = a[n * k + q];
                    a[n * k + p] = c * akp - s * akq;
                    a[n * k + q] = s * akp + c * akq;
                }
                for (k = 0; k < n; k++) {
                    float apk = a[n * p + k], aqk = a[n * q + k];
                    a[n * p + k] = c * apk - s * aqk;
                    a[n * q + k] = s * apk + c * aqk;
                }
            }
        }
    }
    for (p = 0; p < n; p++) {
        eig[p] = a[n * p + p];
    }
    return 0;
}

float cal_condition_equilibrated(const float *a, int n, float *work)
{
    float d[CAL_LINALG_MAX_N], eig[CAL_LINALG_MAX_N];
    float lo, hi;
    int i, j;
    if (n < 1 || n > CAL_LINALG_MAX_N) {
        return INFINITY;
    }
    for (i = 0; i < n; i++) {
        if (!(a[n * i + i] > 0.0f) || !isfinite(a[n * i + i])) {
            return INFINITY;
        }
        d[i] = 1.0f / sqrtf(a[n * i + i]);
    }
    for (i = 0; i < n; i++) {
        for (j = 0; j < n; j++) {
            work[n * i + j] = d[i] * a[n * i + j] * d[j];
        }
    }
    if (cal_sym_eigenvalues(work, n, eig) != 0) {
        return INFINITY;
    }
    lo = eig[0];
    hi = eig[0];
    for (i = 1; i < n; i++) {
        lo = eig[i] < lo ? eig[i] : lo;
        hi = eig[i] > hi ? eig[i] : hi;
    }
    if (!(lo > 0.0f)) {
        return INFINITY;
    }
    return hi / lo;
}
