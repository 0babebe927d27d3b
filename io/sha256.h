#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace bodyspace::io {

// Lower-case hex SHA-256 (OpenSSL EVP).
std::string Sha256Hex(std::string_view bytes);
std::string Sha256OfFile(const std::filesystem::path& path);

}  // namespace bodyspace::io
