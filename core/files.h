#pragma once

// Whole-file reads and atomic writes, with errors that name the file.

#include <string>
#include <string_view>

namespace gtrs::core {

// The file's bytes; throws InputError(path, ...) when it cannot be read.
std::string ReadFileBytes(const std::string& path);

// Creates the folder and any missing parents; throws InputError(path,
// "cannot create the folder: <the system's reason>") (a regular file in the
// way, a read-only or full file system).
void CreateFolders(const std::string& path);

// `p` as named in the file `file` (a config): absolute as it is, relative
// to the file's folder otherwise, normalised.
std::string PathBeside(const std::string& file, const std::string& p);

// kSynced: on disk before the rename (results and journals, which must
// survive a crash of the machine, not only of the process); kCached: in the
// page cache (scratch files whose reader is another process of the same run).
enum class Durability { kSynced, kCached };

// Writes to `path`.tmp, then renames it over `path`, so a reader never sees
// a half-written file; throws InputError(path, "...: <the system's reason>")
// on failure and leaves neither file behind (an existing `path` stays as it
// was). A `path` that is a device or a pipe (/dev/stdout) is written in
// place.
void WriteFileAtomic(const std::string& path, std::string_view bytes,
                     Durability durability = Durability::kSynced);

}  // namespace gtrs::core
