#include "trpo_ros/core/binary_io.h"

#include <zlib.h>

#include <algorithm>
#include <cstring>
#include <limits>
#include <utility>

namespace trpo_ros {

std::uint32_t crc32(const std::uint8_t* data, std::size_t size) {
  // zlib takes at most a uInt of bytes per call.
  uLong crc = ::crc32(0L, Z_NULL, 0);
  while (size > 0) {
    const uInt chunk = static_cast<uInt>(std::min<std::size_t>(size, std::numeric_limits<uInt>::max()));
    crc = ::crc32(crc, data, chunk);
    data += chunk;
    size -= chunk;
  }
  return static_cast<std::uint32_t>(crc);
}

void BinaryWriter::u8(std::uint8_t value) { bytes_.push_back(value); }

void BinaryWriter::u32(std::uint32_t value) {
  for (int i = 0; i < 4; ++i) bytes_.push_back(static_cast<std::uint8_t>(value >> (8 * i)));
}

void BinaryWriter::u64(std::uint64_t value) {
  for (int i = 0; i < 8; ++i) bytes_.push_back(static_cast<std::uint8_t>(value >> (8 * i)));
}

void BinaryWriter::f64(double value) {
  std::uint64_t bits;
  std::memcpy(&bits, &value, sizeof bits);
  u64(bits);
}

void BinaryWriter::string(const std::string& value) {
  u32(static_cast<std::uint32_t>(value.size()));
  raw(reinterpret_cast<const std::uint8_t*>(value.data()), value.size());
}

void BinaryWriter::f64Array(const Eigen::Ref<const Eigen::VectorXd>& values) {
  u32(static_cast<std::uint32_t>(values.size()));
  bytes_.reserve(bytes_.size() + 8 * static_cast<std::size_t>(values.size()));
  for (Eigen::Index i = 0; i < values.size(); ++i) f64(values(i));
}

void BinaryWriter::raw(const std::uint8_t* data, std::size_t size) {
  bytes_.insert(bytes_.end(), data, data + size);
}

void BinaryWriter::crc() { u32(crc32(bytes_.data(), bytes_.size())); }

BinaryReader::BinaryReader(const std::vector<std::uint8_t>& bytes, std::string context)
    : bytes_(bytes), context_(std::move(context)) {}

void BinaryReader::fail(const std::string& problem) const {
  throw BinaryFormatError(context_ + ": " + problem);
}

void BinaryReader::need(std::size_t size, const char* what) const {
  if (remaining() < size) {
    fail(std::string("truncated: ") + what + " needs " + std::to_string(size) +
         " bytes at offset " + std::to_string(position_) + ", only " +
         std::to_string(remaining()) + " left");
  }
}

std::uint8_t BinaryReader::u8(const char* what) {
  need(1, what);
  return bytes_[position_++];
}

std::uint32_t BinaryReader::u32(const char* what) {
  need(4, what);
  std::uint32_t value = 0;
  for (int i = 0; i < 4; ++i) value |= static_cast<std::uint32_t>(bytes_[position_++]) << (8 * i);
  return value;
}

std::uint64_t BinaryReader::u64(const char* what) {
  need(8, what);
  std::uint64_t value = 0;
  for (int i = 0; i < 8; ++i) value |= static_cast<std::uint64_t>(bytes_[position_++]) << (8 * i);
  return value;
}

double BinaryReader::f64(const char* what) {
  const std::uint64_t bits = u64(what);
  double value;
  std::memcpy(&value, &bits, sizeof value);
  return value;
}

std::string BinaryReader::string(const char* what, std::size_t max_length) {
  const std::uint32_t length = u32(what);
  if (length > max_length) {
    fail(std::string(what) + " is " + std::to_string(length) + " bytes long, at most " +
         std::to_string(max_length) + " allowed");
  }
  need(length, what);
  std::string value(reinterpret_cast<const char*>(bytes_.data() + position_), length);
  position_ += length;
  return value;
}

Eigen::VectorXd BinaryReader::f64Array(const char* what, std::size_t max_count) {
  const std::uint32_t count = u32(what);
  if (count > max_count) {
    fail(std::string(what) + " has " + std::to_string(count) + " entries, at most " +
         std::to_string(max_count) + " allowed");
  }
  need(8 * static_cast<std::size_t>(count), what);
  Eigen::VectorXd values(count);
  for (std::uint32_t i = 0; i < count; ++i) values(i) = f64(what);
  return values;
}

void BinaryReader::raw(const char* what, std::uint8_t* out, std::size_t size) {
  need(size, what);
  std::memcpy(out, bytes_.data() + position_, size);
  position_ += size;
}

void BinaryReader::checkCrc() {
  const std::uint32_t expected = crc32(bytes_.data(), position_);
  const std::uint32_t stored = u32("CRC-32");
  if (stored != expected) {
    fail("checksum mismatch (stored CRC-32 " + std::to_string(stored) + ", computed " +
         std::to_string(expected) + "): the file is corrupted");
  }
}

void BinaryReader::expectEnd() {
  if (remaining() != 0) {
    fail(std::to_string(remaining()) + " trailing bytes after the end of the data at offset " +
         std::to_string(position_));
  }
}

}  // namespace trpo_ros
