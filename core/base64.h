#pragma once

// Base64 (RFC 4648, with padding; OpenSSL's EVP_EncodeBlock): pictures
// inlined in self-contained HTML pages as data: URIs.

#include <cstdint>
#include <string>
#include <vector>

namespace gtrs::core {

std::string Base64(const std::vector<uint8_t>& bytes);

}  // namespace gtrs::core
