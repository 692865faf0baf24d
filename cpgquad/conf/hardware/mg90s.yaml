# Four Tower Pro MG90S micro servos on an Arduino Uno or Nano (ATmega328P, 16 MHz), one per leg.
# These are nominal values for an uncalibrated robot; arduino/README.md tells how to measure
# trim_us and direction on yours. Pulse = centre_pulse_us + trim_us + direction * us_per_rad * theta.
defaults:
  - hardware_schema
  - _self_

# FL, FR, HL, HR on Arduino pins 2-5 = PD2..PD5: one AVR port, so one register write switches
# the end of one pulse and the start of the next in the same clock cycle (exact widths), and
# pins 0/1 stay free for the USB serial. The servos are mounted mirrored on the two sides: a
# longer pulse turns a left servo's horn (and foot) forward but a right servo's backward, so
# the right legs get direction -1. If a leg swings backward when the gait starts, flip its sign.
legs:
  FL: {pin: 2, direction: 1, trim_us: 0.0}
  FR: {pin: 3, direction: -1, trim_us: 0.0}
  HL: {pin: 4, direction: 1, trim_us: 0.0}
  HR: {pin: 5, direction: -1, trim_us: 0.0}

board:
  fqbn: arduino:avr:uno       # the Nano (ATmega328P) takes the same sketch: arduino:avr:nano
  f_cpu: 16000000             # Hz; Timer1 at F_CPU/8 ticks every 0.5 us
  flash_bytes: 32256          # 32 KiB less the 512-byte Optiboot bootloader of the Uno
  ram_bytes: 2048
  code_reserve_bytes: 4096    # flash kept for code when sizing a playback table; the firmware
                              # without its table measures ~2.6 KB (see arduino/README.md)

# The servo frame (one pulse per servo every 20 ms) is robot.servo_frame_period_us
# (conf/robot/): the simulated servos and this firmware read that one field.
centre_pulse_us: 1500.0  # us; the middle of the travel, set as "leg hanging straight down"
us_per_rad: 636.6        # us/rad = 2000 us per 180 deg: MG90S units sweep ~180 deg over
                         # 500-2500 us (the datasheet's 1-2 ms for +-90 deg understates it)
min_pulse_us: 500.0      # us; the ends of that sweep. Pulses beyond them drive the servo
max_pulse_us: 2500.0     # into its end stop, where it stalls and heats up
