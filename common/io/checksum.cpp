// Checksums (see checksum.hpp).
#include "common/io/checksum.hpp"

#include <cstring>

#include "common/io/error.hpp"

namespace dnf::io {

namespace {
inline uint32_t rot32(uint32_t x, int k) { return (x << k) | (x >> (32 - k)); }
inline uint64_t rot64(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
}  // namespace

uint32_t lookup3(const void* data, size_t length, uint32_t initval) {
  const uint8_t* k = static_cast<const uint8_t*>(data);
  uint32_t a, b, c;
  a = b = c = 0xdeadbeefu + static_cast<uint32_t>(length) + initval;
  const auto word = [](const uint8_t* p) {
    return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
  };
  while (length > 12) {
    a += word(k);
    b += word(k + 4);
    c += word(k + 8);
    a -= c; a ^= rot32(c, 4);  c += b;
    b -= a; b ^= rot32(a, 6);  a += c;
    c -= b; c ^= rot32(b, 8);  b += a;
    a -= c; a ^= rot32(c, 16); c += b;
    b -= a; b ^= rot32(a, 19); a += c;
    c -= b; c ^= rot32(b, 4);  b += a;
    length -= 12;
    k += 12;
  }
  if (length == 0) return c;
  // The last 1..12 bytes, zero-padded, added the same way.
  uint8_t tail[12] = {0};
  std::memcpy(tail, k, length);
  a += word(tail);
  b += word(tail + 4);
  c += word(tail + 8);
  c ^= b; c -= rot32(b, 14);
  a ^= c; a -= rot32(c, 11);
  b ^= a; b -= rot32(a, 25);
  c ^= b; c -= rot32(b, 16);
  a ^= c; a -= rot32(c, 4);
  b ^= a; b -= rot32(a, 14);
  c ^= b; c -= rot32(b, 24);
  return c;
}

uint64_t checksum64(const void* data, size_t length) {
  constexpr uint64_t p1 = 0x9E3779B185EBCA87ull, p2 = 0xC2B2AE3D27D4EB4Full, p3 = 0x165667B19E3779F9ull;
  const uint8_t* p = static_cast<const uint8_t*>(data);
  uint64_t h = p3 ^ (length * p1);
  size_t i = 0;
  for (; i + 8 <= length; i += 8) {
    uint64_t w;
    std::memcpy(&w, p + i, 8);
    h = rot64(h ^ (w * p2), 31) * p1;
  }
  uint64_t tail = 0;
  std::memcpy(&tail, p + i, length - i);
  h = rot64(h ^ ((tail + (length - i)) * p2), 29) * p1;
  // Final avalanche (every input bit reaches every output bit).
  h ^= h >> 33;
  h *= p2;
  h ^= h >> 29;
  h *= p3;
  return h ^ (h >> 32);
}

std::vector<char> wrap_checked(const char (&magic)[9], std::string_view payload) {
  std::vector<char> bytes(kContainerHeader);
  const uint64_t length = payload.size(), sum = checksum64(payload.data(), payload.size());
  std::memcpy(bytes.data(), magic, 8);
  std::memcpy(bytes.data() + 8, &length, 8);
  std::memcpy(bytes.data() + 16, &sum, 8);
  bytes.insert(bytes.end(), payload.begin(), payload.end());
  return bytes;
}

std::string_view unwrap_checked(const std::vector<char>& bytes, const char (&magic)[9], const std::string& what,
                                const std::string& where) {
  if (bytes.size() < kContainerHeader || std::memcmp(bytes.data(), magic, 8) != 0)
    throw InputError("not a " + what, where);
  uint64_t length = 0, sum = 0;
  std::memcpy(&length, bytes.data() + 8, 8);
  std::memcpy(&sum, bytes.data() + 16, 8);
  const uint64_t have = bytes.size() - kContainerHeader;
  if (length != have)
    throw InputError(what + " truncated or extended (" + std::to_string(have) + " bytes after the header, the header says " +
                         std::to_string(length) + ")",
                     where, "delete it and start again, or use a copy");
  if (checksum64(bytes.data() + kContainerHeader, have) != sum)
    throw InputError(what + " damaged (checksum mismatch)", where, "delete it and start again, or use a copy");
  return std::string_view(bytes.data() + kContainerHeader, have);
}

}  // namespace dnf::io
