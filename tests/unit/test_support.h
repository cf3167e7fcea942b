/* Shared helpers of the unit tests: cmocka's required includes and a small
 * deterministic PRNG (xorshift64*, Vigna 2016) so random tests repeat. */
#ifndef ADCS_TEST_SUPPORT_H
#define ADCS_TEST_SUPPORT_H

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <string.h>

#include "golden_frames.h"

typedef struct {
    uint64_t s;
} test_rng_t;

static inline void test_rng_seed(test_rng_t *r, uint64_t seed)
{
    r->s = seed ? seed : 0x9E3779B97F4A7C15ull;
}

static inline uint64_t test_rng_next(test_rng_t *r)
{
    r->s ^= r->s >> 12;
    r->s ^= r->s << 25;
    r->s ^= r->s >> 27;
    return r->s * 0x2545F4914F6CDD1Dull;
}

static inline uint32_t test_rng_below(test_rng_t *r, uint32_t n)
{
    return (uint32_t)(test_rng_next(r) % n);
}

/* Fill msg with the golden sample called name; fails the test if there is none. */
static inline void golden_sample(const char *name, adcs_msg_t *msg)
{
    size_t k;
    for (k = 0; k < golden_case_count; k++) {
        if (strcmp(golden_cases[k].name, name) == 0) {
            golden_cases[k].fill(msg);
            return;
        }
    }
    fail_msg("no golden case %s", name);
}

#endif
