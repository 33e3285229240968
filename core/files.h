#pragma once

// Whole-file reads and atomic writes, with errors that name the file.

#include <string>

namespace gtrs::core {

// The file's bytes; throws InputError(path, ...) when it cannot be read.
std::string ReadFileBytes(const std::string& path);
// Writes to `path`.tmp, then renames it over `path`, so a reader never sees
// a half-written file; throws InputError(path, ...) on failure.
void WriteFileAtomic(const std::string& path, const std::string& bytes);

}  // namespace gtrs::core
