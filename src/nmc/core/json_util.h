// Typed access to JSON input that names the file and field on failure.
#ifndef NMC_CORE_JSON_UTIL_H_
#define NMC_CORE_JSON_UTIL_H_

#include <nlohmann/json.hpp>
#include <string>

#include "nmc/core/check.h"

namespace nmc {

using Json = nlohmann::json;

// Parses `text`; a syntax error or a number out of range (1e400) throws
// InputError naming `source`.
Json ParseJson(const std::string& text, const std::string& source);

// Reads and parses the JSON file at `path`.
Json LoadJsonFile(const std::string& path);

// Writes `j` (indented) to `path` atomically.
void SaveJsonFile(const std::string& path, const Json& j);

// A cursor into a JSON document that remembers where it is ("rooms[3].type")
// so that every error names the file and the field.
class JsonReader {
 public:
  JsonReader(const Json& j, std::string source, std::string path = "")
      : j_(&j), source_(std::move(source)), path_(std::move(path)) {}

  const Json& json() const { return *j_; }
  const std::string& source() const { return source_; }
  const std::string& path() const { return path_; }

  // Child object field; throws if missing (required) or of the wrong type.
  JsonReader Field(const std::string& key) const;
  bool Has(const std::string& key) const;
  // Element i of an array.
  JsonReader At(size_t i) const;
  // Size of an array (throws if not an array).
  size_t ArraySize() const;

  double GetDouble() const;
  // An integer that fits int64_t (larger ones fail rather than wrap).
  int64_t GetInt() const;
  // An integer that fits int (settings, counts, indices): fails rather than
  // wrapping at 32 bits.
  int GetInt32() const;
  // An integer in [lo, hi] (sizes that allocate: a model's hidden size, a
  // frame count), else a failure naming the range.
  int GetIntIn(int lo, int hi) const;
  // A non-negative integer up to 2^64 - 1 (seeds).
  uint64_t GetUint64() const;
  bool GetBool() const;
  std::string GetString() const;

  // Shorthands for Field(key).GetX().
  double Double(const std::string& key) const { return Field(key).GetDouble(); }
  int64_t Int(const std::string& key) const { return Field(key).GetInt(); }
  int Int32(const std::string& key) const { return Field(key).GetInt32(); }
  int IntIn(const std::string& key, int lo, int hi) const { return Field(key).GetIntIn(lo, hi); }
  bool Bool(const std::string& key) const { return Field(key).GetBool(); }
  std::string String(const std::string& key) const {
    return Field(key).GetString();
  }

  // Throws InputError naming this field with `what`.
  [[noreturn]] void Fail(const std::string& what) const;

 private:
  const Json* j_;
  std::string source_;
  std::string path_;
};

}  // namespace nmc

#endif  // NMC_CORE_JSON_UTIL_H_
