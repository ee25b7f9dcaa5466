// CRC-32C (Castagnoli): the check of every packet. Reflected polynomial 0x82F63B78, initial value
// and final XOR 0xFFFFFFFF; "123456789" gives 0xE3069283 (the iSCSI / RFC 3720 CRC).
#pragma once

#include <cstdint>
#include <span>

namespace hanim::codec {

// CRC-32C of `bytes`. To checksum data given in pieces, pass the previous result as `crc`:
// crc32c(b, crc32c(a)) == crc32c(a followed by b). Reads only `bytes`; cannot fail.
std::uint32_t crc32c(std::span<const std::uint8_t> bytes, std::uint32_t crc = 0);

namespace detail {
// The table-driven path crc32c() takes without the SSE4.2 instruction (for tests: both paths
// must agree).
std::uint32_t crc32c_portable(std::span<const std::uint8_t> bytes, std::uint32_t crc = 0);
}  // namespace detail

}  // namespace hanim::codec
