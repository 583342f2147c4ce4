#pragma once
/// @file binary_io.h
/// Little-endian fixed-width binary fields with a trailing CRC-32, the encoding of the
/// policy file (policy_file.h) and the trainer checkpoint (trainer.h).

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace trpo_ros {

/// Bytes that do not decode: "<context>: <problem>". The decoders of each file kind
/// rethrow it as their own error (PolicyFileError, CheckpointError).
class BinaryFormatError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// CRC-32 (IEEE 802.3, reflected: zlib's crc32) of `size` bytes.
std::uint32_t crc32(const std::uint8_t* data, std::size_t size);

/// Appends little-endian fixed-width fields to a byte buffer.
class BinaryWriter {
 public:
  void u8(std::uint8_t value);
  void u32(std::uint32_t value);
  void u64(std::uint64_t value);
  void f64(double value);  ///< IEEE-754 binary64 bit pattern
  void string(const std::string& value);  ///< u32 length, then the bytes
  void f64Array(const Eigen::Ref<const Eigen::VectorXd>& values);  ///< u32 count, values
  void raw(const std::uint8_t* data, std::size_t size);
  /// Appends the CRC-32 of everything written so far.
  void crc();
  const std::vector<std::uint8_t>& bytes() const { return bytes_; }

 private:
  std::vector<std::uint8_t> bytes_;
};

/// Reads what BinaryWriter writes, checking that every field fits in the remaining
/// bytes and every count is within its bound before allocating.
/// Errors: BinaryFormatError "<context>: <problem>".
class BinaryReader {
 public:
  BinaryReader(const std::vector<std::uint8_t>& bytes, std::string context);

  std::uint8_t u8(const char* what);
  std::uint32_t u32(const char* what);
  std::uint64_t u64(const char* what);
  double f64(const char* what);
  std::string string(const char* what, std::size_t max_length);
  Eigen::VectorXd f64Array(const char* what, std::size_t max_count);
  /// Reads `size` raw bytes into `out`.
  void raw(const char* what, std::uint8_t* out, std::size_t size);
  /// Reads a u32 CRC and checks it against the CRC-32 of all bytes before it.
  void checkCrc();
  /// Throws unless every byte has been consumed.
  void expectEnd();

  std::size_t remaining() const { return bytes_.size() - position_; }
  std::size_t position() const { return position_; }
  [[noreturn]] void fail(const std::string& problem) const;

 private:
  void need(std::size_t size, const char* what) const;

  const std::vector<std::uint8_t>& bytes_;
  std::string context_;
  std::size_t position_ = 0;
};

}  // namespace trpo_ros
