/*
 * pin_trace: run an ATmega328P firmware in simavr and print every change of the given ports.
 *
 *   pin_trace FIRMWARE.elf SECONDS PORTS...      e.g.  pin_trace sketch.elf 1.25 D B
 *
 * Prints "# f_cpu <Hz>", then one line "<cycle> <port letter> <port value, hex>" per change of
 * a port's output pins, and ends with "# end <cycle> <state>". The cycle count is the AVR's
 * own clock, so a pulse width in us is the difference of two cycle counts divided by f_cpu/1e6.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <simavr/avr_ioport.h>
#include <simavr/sim_avr.h>
#include <simavr/sim_elf.h>

#define F_CPU_HZ 16000000UL

struct watched_port {
    const avr_t *avr;
    char letter;
};

static void on_port_change(struct avr_irq_t *irq, uint32_t value, void *param) {
    const struct watched_port *port = param;
    (void)irq;
    printf("%llu %c %02x\n", (unsigned long long)port->avr->cycle, port->letter, value & 0xFF);
}

int main(int argc, char **argv) {
    if (argc < 4) {
        fprintf(stderr, "usage: %s FIRMWARE.elf SECONDS PORT...\n", argv[0]);
        return 2;
    }
    elf_firmware_t firmware;
    memset(&firmware, 0, sizeof(firmware));
    if (elf_read_firmware(argv[1], &firmware) != 0) {
        fprintf(stderr, "pin_trace: cannot read %s\n", argv[1]);
        return 2;
    }
    avr_t *avr = avr_make_mcu_by_name("atmega328p");
    if (avr == NULL) {
        fprintf(stderr, "pin_trace: simavr has no atmega328p\n");
        return 2;
    }
    avr_init(avr);
    firmware.frequency = F_CPU_HZ;
    avr_load_firmware(avr, &firmware);

    int ports = argc - 3;
    struct watched_port *watched = calloc((size_t)ports, sizeof(*watched));
    for (int i = 0; i < ports; i++) {
        watched[i].avr = avr;
        watched[i].letter = argv[3 + i][0];
        avr_irq_t *irq = avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ(argv[3 + i][0]),
                                       IOPORT_IRQ_PIN_ALL);
        if (irq == NULL) {
            fprintf(stderr, "pin_trace: no port %s\n", argv[3 + i]);
            return 2;
        }
        avr_irq_register_notify(irq, on_port_change, &watched[i]);
    }

    const avr_cycle_count_t end = (avr_cycle_count_t)(atof(argv[2]) * F_CPU_HZ);
    printf("# f_cpu %lu\n", F_CPU_HZ);
    int state = cpu_Running;
    while (avr->cycle < end && (state == cpu_Running || state == cpu_Sleeping)) {
        state = avr_run(avr);
    }
    printf("# end %llu %d\n", (unsigned long long)avr->cycle, state);
    free(watched);
    return (state == cpu_Running || state == cpu_Sleeping) ? 0 : 1;
}
