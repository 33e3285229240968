#pragma once

// Reading and writing `epdms-scene/1` files. Every problem throws
// core::InputError naming the file, the field path and the index, e.g.
// "scene.json: objects[3].states[2].t: times must increase".

#include <string>

#include "core/files.h"
#include "core/scene.h"

namespace gtrs::core {

// Reads a scene file; candidate `.npy` paths are relative to its folder.
Scene ReadScene(const std::string& path);

// Parses scene JSON text. `name` is used in messages; `base_dir` resolves
// relative `.npy` paths.
Scene ParseScene(const std::string& text, const std::string& name, const std::string& base_dir);

// Writes a scene as JSON with inline candidates (atomically; kCached for a
// scratch file that another process of the same run reads).
void WriteScene(const Scene& scene, const std::string& path,
                Durability durability = Durability::kSynced);
std::string SceneToJson(const Scene& scene);

// Checks a candidate set: shape, interval (P x interval = 4.0 s), finite
// values. `where` names the source in messages.
void ValidateCandidates(const CandidateSet& set, const std::string& where);

}  // namespace gtrs::core
