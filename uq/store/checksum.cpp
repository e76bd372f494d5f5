#include "uq/store/checksum.hpp"

#include <algorithm>

#include <zlib.h>

namespace rdea::uq {

std::uint32_t crc32_of(const void* data, std::size_t bytes) {
  // zlib takes the length as uInt: feed blocks above 1 GiB in pieces.
  uLong crc = ::crc32(0L, Z_NULL, 0);
  const auto* p = static_cast<const Bytef*>(data);
  while (bytes > 0) {
    const auto piece = static_cast<uInt>(std::min<std::size_t>(bytes, std::size_t{1} << 30));
    crc = ::crc32(crc, p, piece);
    p += piece;
    bytes -= piece;
  }
  return static_cast<std::uint32_t>(crc);
}

}  // namespace rdea::uq
