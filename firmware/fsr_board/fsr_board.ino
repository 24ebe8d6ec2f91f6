// fsr_board.ino — buttock-contact FSR board (seatedwalk_dsl): 8 FSR406 on A0..A7
// (A0..A3 left buttock, A4..A7 right), sampled at a configurable rate and sent as
// framed, sequence-numbered, CRC-checked SAMPLES frames. Builds for an Arduino Nano
// (ATmega328P, 8 analog inputs) with arduino-cli or the Arduino IDE.
//
// The wire format is documented in one place: runtime/wire.py.

#include <Arduino.h>

static const uint8_t SYNC0 = 0xA5, SYNC1 = 0x5A;
static const uint8_t T_SAMPLES = 0x01, T_PONG = 0x02, T_VERSION = 0x03, T_RATE_OK = 0x04;
static const uint8_t T_PING = 0x10, T_GET_VERSION = 0x11, T_SET_RATE = 0x12;
static const char VERSION_TEXT[] = "fsr_board 1.0";
static const uint8_t CHANNELS = 8;

static uint8_t seq = 0;
static uint16_t rate_hz = 50;
static uint32_t next_us = 0;

static uint16_t crc16(const uint8_t *data, uint8_t len, uint16_t crc) {
  for (uint8_t i = 0; i < len; i++) {
    crc ^= (uint16_t)data[i] << 8;
    for (uint8_t b = 0; b < 8; b++) crc = (crc & 0x8000) ? (crc << 1) ^ 0x1021 : crc << 1;
  }
  return crc;
}

static void send_frame(uint8_t type, const uint8_t *payload, uint8_t n) {
  uint8_t head[4] = {type, seq++, n, 0};  // length: uint16 little-endian
  uint16_t crc = crc16(head, 4, 0xFFFF);
  crc = crc16(payload, n, crc);
  Serial.write(SYNC0);
  Serial.write(SYNC1);
  Serial.write(head, 4);
  Serial.write(payload, n);
  Serial.write((uint8_t)(crc >> 8));
  Serial.write((uint8_t)(crc & 0xFF));
}

static void send_samples() {
  uint8_t payload[1 + 2 * CHANNELS];
  payload[0] = CHANNELS;
  for (uint8_t c = 0; c < CHANNELS; c++) {
    uint16_t v = analogRead(A0 + c);  // 10-bit: 0..1023
    payload[1 + 2 * c] = v & 0xFF;
    payload[2 + 2 * c] = v >> 8;
  }
  send_frame(T_SAMPLES, payload, sizeof payload);
}

// Commands arrive in the same framing; a frame with a bad CRC is ignored.
static uint8_t rx[64];
static uint8_t rx_len = 0;

static void handle(uint8_t type, const uint8_t *payload, uint8_t n) {
  if (type == T_PING) {
    send_frame(T_PONG, payload, 0);
  } else if (type == T_GET_VERSION) {
    send_frame(T_VERSION, (const uint8_t *)VERSION_TEXT, sizeof VERSION_TEXT - 1);
  } else if (type == T_SET_RATE && n == 2) {
    uint16_t r = payload[0] | (uint16_t)payload[1] << 8;
    if (r >= 1 && r <= 1000) rate_hz = r;
    uint8_t ack[2] = {(uint8_t)(rate_hz & 0xFF), (uint8_t)(rate_hz >> 8)};
    send_frame(T_RATE_OK, ack, 2);
  }
}

static void poll_commands() {
  while (Serial.available()) {
    uint8_t b = Serial.read();
    if (rx_len == 0 && b != SYNC0) continue;
    if (rx_len == 1 && b != SYNC1) { rx_len = 0; continue; }
    rx[rx_len++] = b;
    if (rx_len >= 6) {
      uint16_t n = rx[4] | (uint16_t)rx[5] << 8;
      if (n > sizeof rx - 8) { rx_len = 0; continue; }
      if (rx_len == 8 + n) {
        uint16_t crc = (uint16_t)rx[6 + n] << 8 | rx[7 + n];
        if (crc16(rx + 2, 4 + n, 0xFFFF) == crc) handle(rx[2], rx + 6, n);
        rx_len = 0;
      }
    }
  }
}

void setup() {
  Serial.begin(1000000);  // 1 Mbaud
  next_us = micros();
}

void loop() {
  poll_commands();
  uint32_t now = micros();
  if ((int32_t)(now - next_us) >= 0) {
    next_us += 1000000UL / rate_hz;
    send_samples();
  }
}
