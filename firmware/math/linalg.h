/*
 * Small dense linear algebra for the calibration solvers (float32, row-major
 * n x n arrays with n <= CAL_LINALG_MAX_N, no heap).
 */
#ifndef ADCS_MATH_LINALG_H
#define ADCS_MATH_LINALG_H

#include "../adcs_check.h"

#ifdef __cplusplus
extern "C" {
#endif

#define CAL_LINALG_MAX_N 32

/*
 * In-place Cholesky factor of the symmetric n x n matrix a (lower triangle
 * read and overwritten with L, a = L L^T; Golub & Van Loan 2013, alg. 4.2.1).
 * Returns 0, or -1 when a pivot is not positive and finite (a then partly
 * overwritten) or n is out of range.
 */
ADCS_NODISCARD int cal_cholesky(float *a, int n);

/* Solve L L^T x = b with the factor of cal_cholesky(); x may alias b. */
void cal_cholesky_solve(const float *l, int n, const float *b, float *x);

/*
 * Eigenvalues of the symmetric n x n matrix a by cyclic Jacobi rotations
 * (Golub & Van Loan 2013, sec. 8.5); a is destroyed. eig receives them in
 * no particular order. Returns 0, or -1 for a bad n or non-finite input.
 */
ADCS_NODISCARD int cal_sym_eigenvalues(float *a, int n, float *eig);

/*
 * Condition number lambda_max / lambda_min of the symmetric positive
 * semi-definite n x n matrix a after equilibration D a D, D = diag(a)^-1/2
 * (which removes the effect of parameter units). work holds n * n floats.
 * Returns the condition number, or +Inf when a diagonal element or an
 * eigenvalue is not positive.
 */
float cal_condition_equilibrated(const float *a, int n, float *work);

#ifdef __cplusplus
}
#endif

#endif /* ADCS_MATH_LINALG_H */
