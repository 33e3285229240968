#pragma once

// SHA-256 (OpenSSL's EVP, private to gtrs_core) for the hashes that tie
// results to their inputs: suites, vocabularies, datasets.

#include <memory>
#include <string>
#include <string_view>

namespace gtrs::core {

class Sha256 {
 public:
  Sha256();
  ~Sha256();
  Sha256(const Sha256&) = delete;
  Sha256& operator=(const Sha256&) = delete;

  void Update(std::string_view bytes);
  void Update(const void* data, size_t size);
  // Lower-case hex; the object is spent afterwards.
  std::string HexDigest();

 private:
  struct Ctx;
  std::unique_ptr<Ctx> ctx_;
};

std::string Sha256Hex(std::string_view bytes);

}  // namespace gtrs::core
