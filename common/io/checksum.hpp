// Checksums: lookup3 (HDF5's metadata checksum, to check a superblock before the library reads
// it) and a 64-bit checksum for our own containers (checkpoints).
#pragma once
#include <cstddef>
#include <cstdint>

namespace dnf::io {

// Bob Jenkins' lookup3 hash (hashlittle, byte-wise), as HDF5 stores it.
uint32_t lookup3(const void* data, size_t length, uint32_t initval = 0);
// A 64-bit multiply-rotate checksum of the bytes; any change of a byte changes it (barring a
// 2^-64 chance). Not cryptographic.
uint64_t checksum64(const void* data, size_t length);

}  // namespace dnf::io
