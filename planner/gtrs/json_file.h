#pragma once

// A JSON file read whole (internal to planner/gtrs/: configs, dataset and
// checkpoint manifests); unreadable or malformed files are refused naming
// the file and what it should have been.

#include <nlohmann/json.hpp>
#include <string>

#include "core/error.h"
#include "core/files.h"

namespace gtrs::planner {

template <typename Json = nlohmann::json>
Json ReadJsonFile(const std::string& path, const std::string& what) {
  try {
    return Json::parse(core::ReadFileBytes(path));
  } catch (const nlohmann::json::exception& e) {
    throw core::InputError(path, "not a valid " + what + ": " + e.what());
  }
}

}  // namespace gtrs::planner
