#pragma once

// Errors for bad input. Every message says where (file, field path, index)
// and what, e.g. "scene.json: objects[3].states[2].t: times must increase".

#include <stdexcept>
#include <string>

namespace gtrs::core {

class InputError : public std::runtime_error {
 public:
  InputError(const std::string& where, const std::string& what)
      : std::runtime_error(where.empty() ? what : where + ": " + what),
        where_(where),
        what_(what) {}

  const std::string& where() const { return where_; }
  const std::string& problem() const { return what_; }

 private:
  std::string where_;
  std::string what_;
};

// Throws InputError(where, what) unless cond holds.
inline void Require(bool cond, const std::string& where, const std::string& what) {
  if (!cond) throw InputError(where, what);
}

}  // namespace gtrs::core
