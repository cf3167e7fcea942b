/* Per-field boundary payloads (tests/golden/golden_limits.c): the C decoder
 * must return, for every case, exactly the status the independent Python
 * reference implies, and an accepted payload must re-encode unchanged. */
#include <string.h>

#include "adcs/messages.h"
#include "adcs/status.h"
#include "golden_limits.h"
#include "test_support.h"

/* Length of the "<message>.<field>" prefix of a case name. */
static size_t field_key_len(const char *name)
{
    size_t n = 0;
    while (name[n] != '\0' && name[n] != '[' && name[n] != ' ') {
        n++;
    }
    return n;
}

static int is_zero(const void *p, size_t n)
{
    const uint8_t *b = (const uint8_t *)p;
    size_t i;
    for (i = 0; i < n; i++) {
        if (b[i] != 0u) {
            return 0;
        }
    }
    return 1;
}

static void every_limit_case_decodes_as_expected(void **state)
{
    size_t k;
    size_t failures = 0;
    (void)state;
    for (k = 0; k < golden_limit_case_count; k++) {
        const golden_limit_case_t *c = &golden_limit_cases[k];
        adcs_msg_t msg;
        int rc;
        memset(&msg, 0xA5, sizeof msg);
        rc = adcs_msg_decode(c->msg_id, c->payload, c->payload_len, &msg);
        if (rc != c->expect) {
            print_error("%s: expected %s, adcs_msg_decode returned %s\n", c->name,
                        adcs_status_name(c->expect), adcs_status_name(rc));
            failures++;
            continue;
        }
        if (rc != ADCS_OK) {
            if (!is_zero(&msg, sizeof msg)) {
                print_error("%s: %s, but the message was not zeroed\n", c->name,
                            adcs_status_name(rc));
                failures++;
            }
            continue;
        }
        {
            uint8_t buf[ADCS_MSG_MAX_PAYLOAD];
            size_t n = 0;
            int erc;
            if (msg.id != c->msg_id) {
                print_error("%s: decoded id %u, expected %u\n", c->name, (unsigned)msg.id,
                            (unsigned)c->msg_id);
                failures++;
                continue;
            }
            erc = adcs_msg_encode(&msg, buf, sizeof buf, &n);
            if (erc != ADCS_OK) {
                print_error("%s: decoded, but adcs_msg_encode returned %s\n", c->name,
                            adcs_status_name(erc));
                failures++;
            } else if (n != c->payload_len || memcmp(buf, c->payload, n) != 0) {
                print_error("%s: re-encoded to %u bytes that differ from the %u payload bytes\n",
                            c->name, (unsigned)n, (unsigned)c->payload_len);
                failures++;
            }
        }
    }
    assert_int_equal(failures, 0);
}

/* Every case names a message of its id; the distinct "<message>.<field>"
 * prefixes are exactly the fields the generator counted, and each of them
 * has at least one case the decoder must reject. */
static void every_constrained_field_has_cases(void **state)
{
    size_t k;
    size_t j;
    size_t fields = 0;
    (void)state;
    assert_true(golden_limit_fields_covered > 0u);
    assert_true(golden_limit_case_count > golden_limit_fields_covered);
    for (k = 0; k < golden_limit_case_count; k++) {
        const golden_limit_case_t *c = &golden_limit_cases[k];
        const char *msg_name = adcs_msg_name(c->msg_id);
        size_t key = field_key_len(c->name);
        size_t lo = 0;
        size_t hi = 0;
        int seen = 0;
        int rejected = 0;
        assert_non_null(msg_name);
        assert_true(strlen(msg_name) < key);
        assert_memory_equal(c->name, msg_name, strlen(msg_name));
        assert_int_equal(c->name[strlen(msg_name)], '.');
        assert_int_equal(adcs_msg_payload_bounds(c->msg_id, &lo, &hi), ADCS_OK);
        assert_in_range(c->payload_len, lo, hi);
        assert_int_not_equal(c->expect, ADCS_ERR_LENGTH);
        for (j = 0; j < k; j++) {
            if (field_key_len(golden_limit_cases[j].name) == key &&
                memcmp(golden_limit_cases[j].name, c->name, key) == 0) {
                seen = 1;
                break;
            }
        }
        if (seen) {
            continue;
        }
        fields++;
        for (j = k; j < golden_limit_case_count; j++) {
            if (field_key_len(golden_limit_cases[j].name) == key &&
                memcmp(golden_limit_cases[j].name, c->name, key) == 0 &&
                golden_limit_cases[j].expect != ADCS_OK) {
                rejected = 1;
            }
        }
        if (!rejected) {
            print_error("%.*s: no case the decoder must reject\n", (int)key, c->name);
        }
        assert_true(rejected);
    }
    assert_int_equal(fields, golden_limit_fields_covered);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(every_limit_case_decodes_as_expected),
        cmocka_unit_test(every_constrained_field_has_cases),
    };
    return cmocka_run_group_tests_name("limits", tests, NULL, NULL);
}
