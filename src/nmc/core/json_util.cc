#include "nmc/core/json_util.h"

#include <cmath>
#include <limits>

#include "nmc/core/file_io.h"

namespace nmc {

Json ParseJson(const std::string& text, const std::string& source) {
  try {
    return Json::parse(text);
  } catch (const Json::exception& e) {  // parse_error, or out_of_range for 1e400
    ThrowInputError(source, "", std::string("not valid JSON: ") + e.what());
  }
}

Json LoadJsonFile(const std::string& path) {
  return ParseJson(ReadFile(path), path);
}

void SaveJsonFile(const std::string& path, const Json& j) {
  WriteFileAtomic(path, j.dump(1) + "\n");
}

void JsonReader::Fail(const std::string& what) const {
  ThrowInputError(source_, path_.empty() ? "<root>" : path_, what);
}

bool JsonReader::Has(const std::string& key) const {
  return j_->is_object() && j_->contains(key);
}

JsonReader JsonReader::Field(const std::string& key) const {
  const std::string child = path_.empty() ? key : path_ + "." + key;
  if (!j_->is_object()) Fail("expected an object");
  auto it = j_->find(key);
  if (it == j_->end())
    ThrowInputError(source_, child, "missing required field");
  return JsonReader(*it, source_, child);
}

JsonReader JsonReader::At(size_t i) const {
  if (!j_->is_array()) Fail("expected an array");
  if (i >= j_->size()) Fail("index " + std::to_string(i) + " out of range");
  return JsonReader((*j_)[i], source_, path_ + "[" + std::to_string(i) + "]");
}

size_t JsonReader::ArraySize() const {
  if (!j_->is_array()) Fail("expected an array");
  return j_->size();
}

double JsonReader::GetDouble() const {
  if (!j_->is_number()) Fail("expected a number");
  const double v = j_->get<double>();
  if (!std::isfinite(v)) Fail("expected a finite number");
  return v;
}

int64_t JsonReader::GetInt() const {
  if (!j_->is_number_integer()) Fail("expected an integer");
  if (j_->is_number_unsigned() &&
      j_->get<uint64_t>() > static_cast<uint64_t>(std::numeric_limits<int64_t>::max()))
    Fail("integer out of range");
  return j_->get<int64_t>();
}

int JsonReader::GetInt32() const {
  const int64_t v = GetInt();
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max())
    Fail("integer out of range (" + std::to_string(v) + " does not fit 32 bits)");
  return static_cast<int>(v);
}

int JsonReader::GetIntIn(int lo, int hi) const {
  const int64_t v = GetInt();
  if (v < lo || v > hi)
    Fail("expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
         std::to_string(v));
  return static_cast<int>(v);
}

uint64_t JsonReader::GetUint64() const {
  if (!j_->is_number_integer()) Fail("expected an integer");
  if (!j_->is_number_unsigned() && j_->get<int64_t>() < 0) Fail("expected a non-negative integer");
  return j_->get<uint64_t>();
}

bool JsonReader::GetBool() const {
  if (!j_->is_boolean()) Fail("expected true or false");
  return j_->get<bool>();
}

std::string JsonReader::GetString() const {
  if (!j_->is_string()) Fail("expected a string");
  return j_->get<std::string>();
}

}  // namespace nmc
