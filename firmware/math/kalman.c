/* Joseph-form scalar Kalman update. Contract in kalman.h. */
#include "kalman.h"

#include <math.h>

int kf_joseph_scalar_update(float *P, int n, int stride, const float *h, float z, float r,
                            float *dx)
{
    float ph[KF_N_MAX], k[KF_N_MAX], aph[KF_N_MAX];
    float s = r, nu = z, hph;
    int i, j;
    if (n < 1 || n > KF_N_MAX || stride < n) {
        return -1;
    }
    for (i = 0; i < n; i++) {
        float acc = 0.0f;
        for (j = 0; j < n; j++) {
            acc += P[i * stride + j] * h[j];
        }
        ph[i] = acc;
        s += h[i] * acc;
        nu -= h[i] * dx[i];
    }
    if (!(s > 0.0f) || !isfinite(s)) {
        return -1;
    }
    /* A P = P - k (P h)^T; (A P) h = P h - k (h^T P h). */
    hph = s - r;
    for (i = 0; i < n; i++) {
        k[i] = ph[i] / s;
        dx[i] += k[i] * nu;
        aph[i] = ph[i] - k[i] * hph;
    }
    /* (A P) A^T = A P - (A P h) k^T, then + r k k^T. */
    for (i = 0; i < n; i++) {
        for (j = 0; j < n; j++) {
            float *p = &P[i * stride + j];
            *p = *p - k[i] * ph[j] - aph[i] * k[j] + r * k[i] * k[j];
        }
    }
    for (i = 0; i < n; i++) {
        for (j = i + 1; j < n; j++) {
            float m = 0.5f * (P[i * stride + j] + P[j * stride + i]);
            P[i * stride + j] = m;
            P[j * stride + i] = m;
        }
    }
    return 0;
}
