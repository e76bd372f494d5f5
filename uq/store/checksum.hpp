#pragma once
/// CRC-32 (zlib's) of the bytes rdea keeps on disk — journal lines, series.bin blocks, cached
/// packings — so that a record changed on disk is found instead of used.

#include <cstddef>
#include <cstdint>

namespace rdea::uq {

/// zlib's CRC-32 of `bytes` bytes at `data`.
std::uint32_t crc32_of(const void* data, std::size_t bytes);

}  // namespace rdea::uq
