/* simavr_host.c — runs fsr_board's firmware in simavr (an emulated ATmega328P at
 * 16 MHz) with its UART on a pseudo-terminal, so the host driver reads the real
 * firmware over a real pty (tests/test_firmware.py).
 *
 *   simavr_host FIRMWARE.elf MILLIVOLTS0 ... MILLIVOLTS7
 *
 * prints "PTY <path>" (among simavr's own messages), then runs until killed. The eight
 * arguments are the voltages on A0..A7 (AVcc = 5 V, so 5000 mV reads 1023).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <simavr/avr_adc.h>
#include <simavr/parts/uart_pty.h>
#include <simavr/sim_avr.h>
#include <simavr/sim_elf.h>

static uart_pty_t uart;

int main(int argc, char **argv) {
    if (argc != 10) {
        fprintf(stderr, "usage: %s FIRMWARE.elf MV0 MV1 MV2 MV3 MV4 MV5 MV6 MV7\n", argv[0]);
        return 2;
    }
    elf_firmware_t firmware;
    memset(&firmware, 0, sizeof firmware);
    if (elf_read_firmware(argv[1], &firmware) != 0) {
        fprintf(stderr, "cannot read %s\n", argv[1]);
        return 1;
    }
    strcpy(firmware.mmcu, "atmega328p");
    firmware.frequency = 16000000;
    avr_t *avr = avr_make_mcu_by_name(firmware.mmcu);
    if (!avr) return 1;
    avr_init(avr);
    avr->avcc = avr->aref = 5000;  /* millivolts: a 5 V Nano */
    avr_load_firmware(avr, &firmware);
    for (int i = 0; i < 8; i++) {
        avr_raise_irq(avr_io_getirq(avr, AVR_IOCTL_ADC_GETIRQ, ADC_IRQ_ADC0 + i), atoi(argv[2 + i]));
    }
    uart_pty_init(avr, &uart);
    uart_pty_connect(&uart, '0');
    printf("PTY %s\n", uart.pty.slavename);
    fflush(stdout);
    for (;;) {
        int state = avr_run(avr);
        if (state == cpu_Done || state == cpu_Crashed) break;
    }
    uart_pty_stop(&uart);
    return 0;
}
