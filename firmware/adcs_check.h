/*
 * Invariant checks and unused-status warnings of the flight code (STYLE.md,
 * "Errors and memory": bad input returns an error, a broken invariant is a
 * bug). In flight a broken invariant must neither abort nor pass silently:
 * ADCS_CHECK counts it (adcs_t health.check_failures, sent in telemetry) and
 * the call site handles it. Compiled in every build, flight included.
 */
#ifndef ADCS_ADCS_CHECK_H
#define ADCS_ADCS_CHECK_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* A status the caller must look at: C++17 [[nodiscard]] (silenced by a (void) cast), GCC's
 * and Clang's warn_unused_result in C, empty elsewhere. GCC warns even on a (void) cast of
 * such a call in C: discard one on purpose with ADCS_IGNORE_STATUS. */
#if defined(__cplusplus) && __cplusplus >= 201703L
#define ADCS_NODISCARD [[nodiscard]]
#elif defined(__GNUC__) || defined(__clang__)
#define ADCS_NODISCARD __attribute__((warn_unused_result))
#else
#define ADCS_NODISCARD
#endif

/* Discard the int status of `call` on purpose; the call site says why in a comment. */
#define ADCS_IGNORE_STATUS(call)                                                                   \
    do {                                                                                           \
        const int adcs_ignored_status_ = (call);                                                   \
        (void)adcs_ignored_status_;                                                                \
    } while (0)

/* Count one broken invariant in *failures (saturating). Returns 0, the value of a failed
 * ADCS_CHECK. */
static inline int adcs_check_failed(uint32_t *failures)
{
    if (*failures < UINT32_MAX) {
        (*failures)++;
    }
    return 0;
}

/* 1 when cond holds; else counts the failure in the uint32_t lvalue `failures` and is 0:
 * `if (!ADCS_CHECK(self->health.check_failures, n <= N_MAX)) { recover }`. */
#define ADCS_CHECK(failures, cond) ((cond) ? 1 : adcs_check_failed(&(failures)))

#ifdef __cplusplus
}
#endif

#endif /* ADCS_ADCS_CHECK_H */
