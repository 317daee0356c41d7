// Checksums: lookup3 (HDF5's metadata checksum, to check a superblock before the library reads
// it) and a 64-bit checksum for our own containers (checkpoints).
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace dnf::io {

// Bob Jenkins' lookup3 hash (hashlittle, byte-wise), as HDF5 stores it.
uint32_t lookup3(const void* data, size_t length, uint32_t initval = 0);
// A 64-bit multiply-rotate checksum of the bytes; any change of a byte changes it (barring a
// 2^-64 chance). Not cryptographic.
uint64_t checksum64(const void* data, size_t length);

// A checked container: an 8-byte magic, the payload's length and its checksum64 (8 bytes each,
// little-endian), then the payload. Readers check all three before anything parses the payload.
inline constexpr size_t kContainerHeader = 24;
std::vector<char> wrap_checked(const char (&magic)[9], std::string_view payload);
// The payload of a container; InputError naming `where` ("not a <what>", "truncated",
// "damaged") when the magic, the length or the checksum is wrong.
std::string_view unwrap_checked(const std::vector<char>& bytes, const char (&magic)[9], const std::string& what,
                                const std::string& where);

}  // namespace dnf::io
