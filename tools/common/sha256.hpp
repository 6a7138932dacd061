// SHA-256 (FIPS 180-4) of bytes, as 64 lower-case hex digits: the digest a cloud and an envelope
// record of their source mesh file (formats/mesh_source.hpp), the same as `sha256sum FILE`.
#pragma once
#include <string>
#include <string_view>

namespace fg::cli {

std::string sha256_hex(std::string_view bytes);

}  // namespace fg::cli
