#include "aeroact/fc/msp.hpp"

#include <stdexcept>
#include <string>

namespace aeroact::fc::msp {

uint8_t crc8_dvb_s2(uint8_t crc, uint8_t byte) {
  crc ^= byte;
  for (int i = 0; i < 8; ++i)
    crc = (crc & 0x80) ? static_cast<uint8_t>((crc << 1) ^ 0xD5) : static_cast<uint8_t>(crc << 1);
  return crc;
}

uint8_t crc8_dvb_s2(std::span<const uint8_t> bytes) {
  uint8_t crc = 0;
  for (uint8_t b : bytes) crc = crc8_dvb_s2(crc, b);
  return crc;
}

void put_u16(std::vector<uint8_t>& out, uint16_t v) {
  out.push_back(static_cast<uint8_t>(v & 0xff));
  out.push_back(static_cast<uint8_t>(v >> 8));
}

uint16_t get_u16(std::span<const uint8_t> p, size_t at) {
  if (at + 2 > p.size()) throw std::out_of_range("MSP payload of " + std::to_string(p.size()) + " bytes");
  return static_cast<uint16_t>(p[at] | (p[at + 1] << 8));
}

int16_t get_i16(std::span<const uint8_t> p, size_t at) {
  return static_cast<int16_t>(get_u16(p, at));
}

std::vector<uint8_t> encode(const Frame& f) {
  std::vector<uint8_t> out = {'$', static_cast<uint8_t>(f.version == Version::V1 ? 'M' : 'X'),
                              static_cast<uint8_t>(f.direction)};
  if (f.version == Version::V1) {
    if (f.payload.size() > 254 || f.command > 254)
      throw std::invalid_argument("MSP v1 carries commands and payloads under 255 (use v2)");
    const auto size = static_cast<uint8_t>(f.payload.size());
    const auto cmd = static_cast<uint8_t>(f.command);
    uint8_t check = size ^ cmd;
    out.push_back(size);
    out.push_back(cmd);
    for (uint8_t b : f.payload) {
      out.push_back(b);
      check ^= b;
    }
    out.push_back(check);
    return out;
  }
  if (f.payload.size() > 0xffff) throw std::invalid_argument("MSP v2 payload over 65535 bytes");
  const size_t start = out.size();
  out.push_back(f.flags);
  put_u16(out, f.command);
  put_u16(out, static_cast<uint16_t>(f.payload.size()));
  out.insert(out.end(), f.payload.begin(), f.payload.end());
  out.push_back(crc8_dvb_s2(std::span<const uint8_t>(out).subspan(start)));
  return out;
}

void Parser::reset() {
  state_ = State::Idle;
  header_.clear();
  frame_.payload.clear();
  pending_ = 0;
}

void Parser::feed(std::span<const uint8_t> bytes) {
  for (uint8_t b : bytes) {
    ++pending_;
    switch (state_) {
      case State::Idle:
        if (b == '$') {
          state_ = State::Start;
        } else {
          ++stats_.garbage_bytes;
          pending_ = 0;
        }
        break;
      case State::Start:
        if (b == 'M' || b == 'X') {
          frame_ = Frame{};
          frame_.version = b == 'M' ? Version::V1 : Version::V2;
          state_ = State::Direction;
        } else {
          stats_.garbage_bytes += pending_ - (b == '$' ? 1 : 0);
          pending_ = b == '$' ? 1 : 0;
          state_ = b == '$' ? State::Start : State::Idle;
        }
        break;
      case State::Direction:
        if (b == '<' || b == '>' || b == '!') {
          frame_.direction = static_cast<char>(b);
          header_.clear();
          state_ = State::Header;
        } else {
          stats_.garbage_bytes += pending_;
          reset();
        }
        break;
      case State::Header: {
        header_.push_back(b);
        const size_t need = frame_.version == Version::V1 ? 2 : 5;
        if (header_.size() < need) break;
        if (frame_.version == Version::V1) {
          size_ = header_[0];
          frame_.command = header_[1];
        } else {
          frame_.flags = header_[0];
          frame_.command = static_cast<uint16_t>(header_[1] | (header_[2] << 8));
          size_ = static_cast<size_t>(header_[3] | (header_[4] << 8));
        }
        if (size_ > max_) {
          ++stats_.oversize;
          stats_.garbage_bytes += pending_;
          reset();
          break;
        }
        state_ = size_ == 0 ? State::Check : State::Payload;
        break;
      }
      case State::Payload:
        frame_.payload.push_back(b);
        if (frame_.payload.size() == size_) state_ = State::Check;
        break;
      case State::Check: {
        uint8_t expected = 0;
        if (frame_.version == Version::V1) {
          expected = static_cast<uint8_t>(header_[0] ^ header_[1]);
          for (uint8_t p : frame_.payload) expected ^= p;
        } else {
          expected = crc8_dvb_s2(header_);
          for (uint8_t p : frame_.payload) expected = crc8_dvb_s2(expected, p);
        }
        if (b == expected) {
          ++stats_.frames;
          const Frame done = std::move(frame_);
          reset();
          on_frame_(done);
        } else {
          ++stats_.bad_checksum;
          reset();
        }
        break;
      }
    }
  }
}

}  // namespace aeroact::fc::msp
