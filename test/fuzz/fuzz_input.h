#pragma once
/// @file fuzz_input.h
/// Turns a fuzzer's bytes into message fields: little-endian numbers, then bytes; past
/// the end every read gives zeros. Array lengths are either the consistent length a
/// header asks for or a free one (a flag byte decides), so the fuzzer reaches both
/// the checks of inconsistent sizes and the code behind them.

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace trpo_ros {
namespace fuzz {

class FuzzInput {
 public:
  FuzzInput(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}

  std::uint8_t u8() { return next<std::uint8_t>(); }
  std::uint32_t u32() { return next<std::uint32_t>(); }
  std::uint64_t u64() { return next<std::uint64_t>(); }
  double f64() { return next<double>(); }
  /// A length: `consistent` or, when the flag byte is odd, a small free one.
  std::size_t length(std::size_t consistent) {
    const std::uint8_t flag = u8();
    return (flag & 1) ? static_cast<std::size_t>(u8()) : consistent;
  }
  std::vector<double> doubles(std::size_t consistent) {
    std::vector<double> values(length(consistent));
    for (double& v : values) v = smallOrRaw();
    return values;
  }
  /// Mostly small values (the interesting range), sometimes any bit pattern (NaN, Inf,
  /// 1e300, subnormals).
  double smallOrRaw() {
    const std::uint8_t kind = u8();
    if (kind < 200) return (static_cast<int>(u8()) - 128) / 16.0;
    return f64();
  }
  std::string text(const std::vector<std::string>& choices) {
    const std::uint8_t pick = u8();
    if (pick < 240 && !choices.empty()) return choices[pick % choices.size()];
    std::string free(u8() % 16, '\0');
    for (char& c : free) c = static_cast<char>(u8());
    return free;
  }
  std::size_t remaining() const { return size_ - position_; }

 private:
  template <typename T>
  T next() {
    T value{};
    const std::size_t n = std::min(sizeof(T), remaining());
    std::memcpy(&value, data_ + position_, n);
    position_ += n;
    return value;
  }

  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t position_ = 0;
};

}  // namespace fuzz
}  // namespace trpo_ros
