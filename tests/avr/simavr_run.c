/*
 * Run an AVR ELF under libsimavr and print what the firmware writes to its
 * console register (GPIOR0, data address 0x3E on the megaAVRs), one line per
 * '\n'. Exit status: 0 when the firmware stopped gracefully (sleep with
 * interrupts off), 1 when it crashed or ran past the cycle limit, 2 on bad
 * arguments or an unreadable ELF.
 *
 * Usage: simavr_run MCU FREQ_HZ ELF [MAX_MCYCLES]
 *
 * The simavr command-line tool of Debian 12 does not print the console
 * register, so the tests drive the library directly.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <simavr/sim_avr.h>
#include <simavr/sim_elf.h>
#include <simavr/sim_io.h>

#define CONSOLE_ADDR 0x3E /* GPIOR0: I/O address 0x1E + 0x20 */

static void console_write(avr_t *avr, avr_io_addr_t addr, uint8_t v, void *param)
{
    (void)param;
    avr->data[addr] = v;
    putchar(v);
    if (v == '\n') {
        fflush(stdout);
    }
}

int main(int argc, char **argv)
{
    elf_firmware_t fw;
    avr_t *avr;
    unsigned long freq;
    unsigned long long max_cycles = 2000ull * 1000000ull;
    int state;

    if (argc < 4 || argc > 5) {
        fprintf(stderr, "usage: %s MCU FREQ_HZ ELF [MAX_MCYCLES]\n", argv[0]);
        return 2;
    }
    freq = strtoul(argv[2], NULL, 10);
    if (argc == 5) {
        max_cycles = strtoull(argv[4], NULL, 10) * 1000000ull;
    }
    memset(&fw, 0, sizeof fw);
    if (elf_read_firmware(argv[3], &fw) != 0) {
        fprintf(stderr, "simavr_run: cannot read ELF %s\n", argv[3]);
        return 2;
    }
    avr = avr_make_mcu_by_name(argv[1]);
    if (avr == NULL) {
        fprintf(stderr, "simavr_run: unknown MCU %s\n", argv[1]);
        return 2;
    }
    avr_init(avr);
    fw.frequency = (uint32_t)freq;
    avr_load_firmware(avr, &fw);
    avr->frequency = (uint32_t)freq;
    avr->log = 1; /* errors only */
    avr_register_io_write(avr, CONSOLE_ADDR, console_write, NULL);
    do {
        state = avr_run(avr);
    } while (state != cpu_Done && state != cpu_Crashed && avr->cycle < max_cycles);
    fflush(stdout);
    if (state != cpu_Done) {
        fprintf(stderr, "simavr_run: firmware %s after %llu cycles\n",
                state == cpu_Crashed ? "crashed" : "did not stop",
                (unsigned long long)avr->cycle);
        return 1;
    }
    fprintf(stderr, "simavr_run: stopped after %llu cycles (%.3f s at %lu Hz)\n",
            (unsigned long long)avr->cycle, (double)avr->cycle / (double)freq, freq);
    return 0;
}
