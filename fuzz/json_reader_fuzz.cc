// The JSON reader every config and manifest goes through
// (core/json_reader.h): parsing and the typed field reads on arbitrary
// bytes give values or a core::InputError, nothing else.

#include <cstddef>
#include <cstdint>
#include <string>

#include "core/error.h"
#include "core/json_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using gtrs::core::JsonField;
  try {
    const nlohmann::json j =
        gtrs::core::ParseJson(std::string(reinterpret_cast<const char*>(data), size), "fuzz");
    const JsonField root(j, "fuzz.json");
    // Every read the readers use, on whatever the document holds.
    for (const char* key : {"a", "format", "name", "scenarios", "seed"}) {
      try {
        if (const auto f = root.Optional(key)) {
          try {
            f->Number();
          } catch (const gtrs::core::InputError&) {
          }
          try {
            f->Int();
          } catch (const gtrs::core::InputError&) {
          }
          try {
            f->Int64();
          } catch (const gtrs::core::InputError&) {
          }
          try {
            f->String();
          } catch (const gtrs::core::InputError&) {
          }
          try {
            f->Bool();
          } catch (const gtrs::core::InputError&) {
          }
          try {
            for (const JsonField& e : f->Array()) e.OnlyKeys({"x"});
          } catch (const gtrs::core::InputError&) {
          }
        }
      } catch (const gtrs::core::InputError&) {
      }
    }
    gtrs::core::Problems p;
    gtrs::core::ReadString(j, "v", p);
    gtrs::core::ReadNumber(j, "v", p);
    gtrs::core::ReadInteger(j, "v", p);
    gtrs::core::ReadBoundedInteger(j, "v", -5, 5, p);
    gtrs::core::ReadStringList(j, "v", p);
    if (j.is_object()) gtrs::core::CheckKeys(j, "v", {"a"}, p);
    (void)p.Report();
  } catch (const gtrs::core::InputError&) {
  }
  return 0;
}
