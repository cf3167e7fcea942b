/*
 * The golden-frame test on an 8-bit AVR (16-bit int and size_t, 32-bit
 * double), run under simavr: every golden frame is encoded, compared byte
 * for byte, decoded, re-encoded and pushed through the stream receiver. The
 * result goes to simavr's console register and ends with one line
 * "avr-golden: N passed, M failed".
 *
 * Built for the ATmega2560 (8 KB RAM) because the golden tables alone would
 * fill an ATmega328P's 2 KB; the core and the C ABI are the same.
 */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>
#include <stdio.h>
#include <string.h>

#include "adcs/frame.h"
#include "adcs/status.h"
#include "avr/avr_mcu_section.h"
#include "golden_frames.h"

AVR_MCU(16000000, "atmega2560");
AVR_MCU_SIMAVR_CONSOLE(&GPIOR0);

static int console_putc(char c, FILE *stream)
{
    (void)stream;
    GPIOR0 = (uint8_t)c;
    return 0;
}

static FILE console = FDEV_SETUP_STREAM(console_putc, NULL, _FDEV_SETUP_WRITE);

static adcs_rx_t rx;
static adcs_frame_t fr;
static adcs_msg_t msg;
static uint8_t out[ADCS_FRAME_MAX_ENCODED];
static uint8_t buf[ADCS_FRAME_MAX_ENCODED];

/* 0 when case g passes every check, else the number of the failed check. */
static int check_case(const golden_case_t *g)
{
    size_t n = 0;
    size_t i;
    int got = 0;
    g->fill(&msg);
    if (adcs_frame_encode_msg(&msg, g->seq, out, sizeof out, &n) != ADCS_OK) {
        return 1;
    }
    if (n != g->frame_len || memcmp(out, g->frame, n) != 0) {
        return 2;
    }
    memcpy(buf, g->frame, g->frame_len);
    if (adcs_frame_decode(buf, g->frame_len, &fr, NULL) != ADCS_OK) {
        return 3;
    }
    if (fr.hdr.seq != g->seq || fr.hdr.msg_id != g->msg_id || fr.hdr.length != g->payload_len) {
        return 4;
    }
    if (adcs_frame_encode_msg(&fr.msg, g->seq, out, sizeof out, &n) != ADCS_OK ||
        n != g->frame_len || memcmp(out, g->frame, n) != 0) {
        return 5;
    }
    for (i = 0; i < g->frame_len; i++) {
        int r = adcs_rx_push(&rx, g->frame[i], &fr);
        if (r < 0) {
            return 6;
        }
        got += r;
    }
    return got == 1 ? 0 : 7;
}

int main(void)
{
    unsigned passed = 0;
    unsigned failed = 0;
    size_t k;
    stdout = &console;
    adcs_rx_init(&rx);
    printf("avr-golden: sizeof(int)=%u sizeof(size_t)=%u sizeof(double)=%u, %u cases\n",
           (unsigned)sizeof(int), (unsigned)sizeof(size_t), (unsigned)sizeof(double),
           (unsigned)golden_case_count);
    for (k = 0; k < golden_case_count; k++) {
        int st = check_case(&golden_cases[k]);
        if (st == 0) {
            passed++;
        } else {
            failed++;
            printf("avr-golden: FAIL %s (check %d)\n", golden_cases[k].name, st);
        }
    }
    if (rx.stats.frames_ok != golden_case_count || adcs_rx_total_rejected(&rx.stats) != 0) {
        failed++;
        printf("avr-golden: FAIL stream counters\n");
    } else {
        passed++;
    }
    printf("avr-golden: %u passed, %u failed\n", passed, failed);
    cli();
    sleep_cpu(); /* simavr ends the run on sleep with interrupts off */
    return 0;
}
