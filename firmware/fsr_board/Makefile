# Builds fsr_board.ino for an Arduino Nano with Debian's Arduino core (arduino-mk,
# arduino-core-avr, gcc-avr): `make` -> build-nano-atmega328/*.elf and .hex.
# (arduino-cli or the Arduino IDE build the sketch as it is; this is for machines
# without them, and for tests/test_firmware.py.)
BOARD_TAG = nano
BOARD_SUB = atmega328
CXXFLAGS_STD = -std=gnu++11
# Debian's Arduino core uses DECIMAL_DIG, which its avr-libc's float.h lacks.
CPPFLAGS += -DDECIMAL_DIG=17
include /usr/share/arduino/Arduino.mk
