#include "core/files.h"

#include <filesystem>
#include <fstream>
#include <iterator>

#include "core/error.h"

namespace gtrs::core {

std::string ReadFileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  Require(static_cast<bool>(in), path, "cannot read the file");
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  Require(!in.bad(), path, "cannot read the file");
  return bytes;
}

void WriteFileAtomic(const std::string& path, const std::string& bytes) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    Require(static_cast<bool>(out), path, "cannot open the file for writing");
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    Require(static_cast<bool>(out), path, "cannot write the file");
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace gtrs::core
