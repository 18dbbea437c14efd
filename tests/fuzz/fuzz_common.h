// Shared by the libFuzzer harnesses (tests/fuzz/fuzz_*.cpp) and the GoogleTest that replays
// the committed corpus and every regression input (tests/cpp/test_fuzz_regressions.cpp), so
// a crash found by the fuzzer is replayed by exactly the same code in the normal and the
// sanitizer builds.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>

namespace skelform::fuzz {

// A result invariant broke (not a clean skelform::Error). Escapes the harness, so libFuzzer
// reports it as a crash (uncaught exception -> abort) and the GoogleTest reports the message.
class InvariantError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

#define SKELFORM_FUZZ_CHECK(cond)                                                                  \
  do {                                                                                              \
    if (!(cond)) throw ::skelform::fuzz::InvariantError(std::string("fuzz invariant failed: ") + #cond + \
                                                        " (" __FILE__ ":" + std::to_string(__LINE__) + ")"); \
  } while (0)

// Reads fixed-size values from the fuzz input; past the end everything is zero, so every
// input is usable and a mutation that shortens it still means something.
class ByteReader {
 public:
  ByteReader(const uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  uint8_t u8() { return pos_ < size_ ? data_[pos_++] : 0; }
  uint16_t u16() { return uint16_t(u8() | (uint16_t(u8()) << 8)); }
  double f64() {
    uint64_t bits = 0;
    for (int i = 0; i < 8; ++i) bits |= uint64_t(u8()) << (8 * i);
    double v;
    std::memcpy(&v, &bits, sizeof v);
    return v;
  }
  std::size_t remaining() const { return pos_ < size_ ? size_ - pos_ : 0; }

 private:
  const uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

}  // namespace skelform::fuzz
