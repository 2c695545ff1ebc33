// Settings, described once (docs/architecture.md, "Settings").
//
// Every config struct of the project has one field table: for each field
// its JSON name, the member it fills, its range or choices and one line of
// help; the default is the struct's own initialiser. From that table come
// the struct's JSON writing and reading (missing fields keep their default;
// unknown, mistyped or out-of-range ones throw InputError naming the file
// and the field), the `nmc settings` listing behind every `--set` flag and
// the settings tables of docs/. A new field is one line:
//
//   const FieldTable<BcConfig>& BcConfigFields() {
//     static const FieldTable<BcConfig> t = FieldTable<BcConfig>("BcConfig", "BC setting")
//         .Int("epochs", &BcConfig::epochs, 1, 100000, "passes over the train split")
//         .Real("lr", &BcConfig::lr, Range::Open(0, 1), "Adam's learning rate");
//     return t;
//   }
//
// Enum names and their parsing come from EnumNames, the same helper for
// every enum read from a file or a flag.
#ifndef NMC_CORE_SETTINGS_H_
#define NMC_CORE_SETTINGS_H_

#include <algorithm>
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <limits>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "nmc/core/check.h"
#include "nmc/core/json_util.h"

namespace nmc {

// A range of numbers, each end open or closed; Any() takes every finite
// value.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  bool hi_open = false;

  static Range Closed(double lo, double hi) { return {lo, hi, false, false}; }
  static Range Open(double lo, double hi) { return {lo, hi, true, true}; }
  static Range OpenClosed(double lo, double hi) { return {lo, hi, true, false}; }
  static Range ClosedOpen(double lo, double hi) { return {lo, hi, false, true}; }
  static Range Above(double lo) { return {lo, std::numeric_limits<double>::infinity(), true, false}; }
  static Range AtLeast(double lo) { return {lo, std::numeric_limits<double>::infinity(), false, false}; }
  static Range Any() { return {}; }

  // True iff `v` lies in the range.
  bool Contains(double v) const;
  // "[0, 1]", "(0, 2]", "any".
  std::string Text() const;
};

// The names of an enum's values, for files, flags and messages.
template <typename E>
class EnumNames {
 public:
  EnumNames(std::initializer_list<std::pair<E, const char*>> names) : names_(names) {}

  // The name of `e` ("?" for a value without one).
  const char* Name(E e) const {
    for (const auto& [v, n] : names_)
      if (v == e) return n;
    return "?";
  }
  // The value named `name`, if any.
  std::optional<E> Find(const std::string& name) const {
    for (const auto& [v, n] : names_)
      if (name == n) return v;
    return std::nullopt;
  }
  // "a, b, c" (or with another separator: "a | b | c").
  std::string List(const char* sep = ", ") const {
    std::string s;
    for (const auto& [v, n] : names_) s += (s.empty() ? "" : sep) + std::string(n);
    return s;
  }
  // The value named `name`; else throws InputError "<source>: field
  // '<field>': 'x' is not one of a, b, c".
  E Parse(const std::string& name, const std::string& source, const std::string& field) const {
    if (auto v = Find(name)) return *v;
    ThrowInputError(source, field, Unknown(name));
  }
  // The same for a JSON string field.
  E Parse(const JsonReader& r) const {
    const std::string name = r.GetString();
    if (auto v = Find(name)) return *v;
    r.Fail(Unknown(name));
  }
  const std::vector<std::pair<E, const char*>>& all() const { return names_; }

 private:
  std::string Unknown(const std::string& name) const {
    return "'" + name + "' is not one of " + List();
  }
  std::vector<std::pair<E, const char*>> names_;
};

// One field as the docs and `nmc settings` show it.
struct FieldInfo {
  std::string name;     // JSON key; a nested section's fields are "section.key"
  std::string type;     // "int", "real", "bool", "string", "seed", or the section's table
  std::string value;    // the default, as JSON text
  std::string range;    // "[1, 4096]", "adam | adamax", "" for none
  std::string help;     // one line
};

// A Markdown table of `fields` (setting, default, range, meaning).
std::string FieldsMarkdown(const std::vector<FieldInfo>& fields);
// The same as aligned plain text, for the terminal.
std::string FieldsText(const std::vector<FieldInfo>& fields);

// The field table of config struct T (see the top of this file).
template <typename T>
class FieldTable {
 public:
  // `name`: the struct's name in the docs ("RlConfig"); `noun`: what an
  // unknown key is called in errors ("RL setting" -> "unknown RL setting").
  FieldTable(std::string name, std::string noun) : name_(std::move(name)), noun_(std::move(noun)) {}

  const std::string& name() const { return name_; }

  // An integer member (int, int64_t or uint64_t) in [lo, hi].
  template <typename I>
  FieldTable&& Int(const char* key, I T::*m, int64_t lo, int64_t hi, const char* help) && {
    return std::move(*this).IntAt(key, [m](T& c) -> I& { return c.*m; }, lo, hi, help);
  }
  // The same for an integer reached by `at(T&)`, e.g. a nested struct's
  // member that the JSON keeps flat.
  template <typename At>
  FieldTable&& IntAt(const char* key, At at, int64_t lo, int64_t hi, const char* help) && {
    using I = std::remove_reference_t<decltype(at(std::declval<T&>()))>;
    static_assert(std::is_integral_v<I>, "Int fields are integers");
    Field f = Make(key, "int", help, "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    f.write = [at, key](const T& c, Json* j) { (*j)[key] = at(const_cast<T&>(c)); };
    f.read = [at, lo, hi](const JsonReader& r, T* c) {
      const int64_t v = r.GetInt();
      if (v < lo || v > hi)
        r.Fail("must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
               std::to_string(v));
      at(*c) = static_cast<I>(v);
    };
    f.value = [at](const T& c) { return Json(at(const_cast<T&>(c))).dump(); };
    f.int_bounds = {lo, hi};
    fields_.push_back(std::move(f));
    return std::move(*this);
  }
  // A seed: any integer in [0, 2^64 - 1].
  FieldTable&& Seed(const char* key, uint64_t T::*m, const char* help) && {
    Field f = Make(key, "seed", help, "[0, 2^64 - 1]");
    f.write = [m, key](const T& c, Json* j) { (*j)[key] = c.*m; };
    f.read = [m](const JsonReader& r, T* c) { c->*m = r.GetUint64(); };
    f.value = [m](const T& c) { return Json(c.*m).dump(); };
    fields_.push_back(std::move(f));
    return std::move(*this);
  }
  // A real member (double or float) in `range`.
  template <typename F>
  FieldTable&& Real(const char* key, F T::*m, Range range, const char* help) && {
    static_assert(std::is_floating_point_v<F>, "Real fields are double or float");
    Field f = Make(key, "real", help, range.Text() == "any" ? "" : range.Text());
    f.write = [m, key](const T& c, Json* j) { (*j)[key] = c.*m; };
    f.read = [m, range](const JsonReader& r, T* c) {
      const double v = r.GetDouble();
      if (!range.Contains(v)) r.Fail("must be in " + range.Text() + ", got " + Json(v).dump());
      c->*m = static_cast<F>(v);
    };
    f.value = [m](const T& c) { return Json(c.*m).dump(); };
    fields_.push_back(std::move(f));
    return std::move(*this);
  }
  FieldTable&& Bool(const char* key, bool T::*m, const char* help) && {
    Field f = Make(key, "bool", help, "true | false");
    f.write = [m, key](const T& c, Json* j) { (*j)[key] = c.*m; };
    f.read = [m](const JsonReader& r, T* c) { c->*m = r.GetBool(); };
    f.value = [m](const T& c) { return Json(c.*m).dump(); };
    fields_.push_back(std::move(f));
    return std::move(*this);
  }
  // A string member, one of `choices` (any string if empty).
  FieldTable&& String(const char* key, std::string T::*m, std::vector<std::string> choices,
                      const char* help) && {
    std::string list;
    for (const std::string& s : choices) list += (list.empty() ? "" : " | ") + s;
    Field f = Make(key, "string", help, list);
    f.write = [m, key](const T& c, Json* j) { (*j)[key] = c.*m; };
    f.read = [m, choices, list](const JsonReader& r, T* c) {
      const std::string v = r.GetString();
      bool ok = choices.empty();
      for (const std::string& s : choices) ok |= v == s;
      if (!ok) r.Fail("'" + v + "' is not one of " + list);
      c->*m = v;
    };
    f.value = [m](const T& c) { return Json(c.*m).dump(); };
    fields_.push_back(std::move(f));
    return std::move(*this);
  }
  // An enum member written as its integer value, in [lo, hi] (files that
  // predate its names keep loading).
  template <typename E>
  FieldTable&& EnumIndex(const char* key, E T::*m, int lo, int hi, const EnumNames<E>& names,
                         const char* help) && {
    std::string list;
    for (int v = lo; v <= hi; ++v)
      list += (list.empty() ? "" : ", ") + std::to_string(v) + " " + names.Name(static_cast<E>(v));
    Field f = Make(key, "int", help, list);
    f.write = [m, key](const T& c, Json* j) { (*j)[key] = static_cast<int>(c.*m); };
    f.read = [m, lo, hi](const JsonReader& r, T* c) {
      const int64_t v = r.GetInt();
      if (v < lo || v > hi)
        r.Fail("must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
               std::to_string(v));
      c->*m = static_cast<E>(v);
    };
    f.value = [m](const T& c) { return Json(static_cast<int>(c.*m)).dump(); };
    fields_.push_back(std::move(f));
    return std::move(*this);
  }
  // An enum member written by its name.
  template <typename E>
  FieldTable&& Enum(const char* key, E T::*m, const EnumNames<E>& names, const char* help) && {
    Field f = Make(key, "string", help, names.List(" | "));
    const EnumNames<E>* n = &names;  // tables and names are static
    f.write = [m, key, n](const T& c, Json* j) { (*j)[key] = n->Name(c.*m); };
    f.read = [m, n](const JsonReader& r, T* c) { c->*m = n->Parse(r); };
    f.value = [m, n](const T& c) { return Json(n->Name(c.*m)).dump(); };
    fields_.push_back(std::move(f));
    return std::move(*this);
  }
  // A nested config struct with its own table.
  template <typename U>
  FieldTable&& Section(const char* key, U T::*m, const FieldTable<U>& table, const char* help) && {
    Field f = Make(key, table.name(), help, "");
    const FieldTable<U>* t = &table;
    f.write = [m, key, t](const T& c, Json* j) { (*j)[key] = t->ToJson(c.*m); };
    f.read = [m, t](const JsonReader& r, T* c) { c->*m = t->FromJson(r, c->*m); };
    f.section = [m, t](const T& c, const std::string& prefix, std::vector<FieldInfo>* out) {
      t->AppendInfo(c.*m, prefix, out);
    };
    fields_.push_back(std::move(f));
    return std::move(*this);
  }
  // A list of `count` integers in [lo, hi] (count 0: any length).
  template <typename I>
  FieldTable&& IntList(const char* key, std::vector<I> T::*m, size_t count, int lo, int hi,
                       const char* help) && {
    Field f = Make(key, "int list", help,
                   (count ? std::to_string(count) + " of " : std::string()) + "[" +
                       std::to_string(lo) + ", " + std::to_string(hi) + "]");
    f.write = [m, key](const T& c, Json* j) { (*j)[key] = c.*m; };
    const std::string what = help;
    f.read = [m, count, lo, hi, what](const JsonReader& r, T* c) {
      std::vector<I> v;
      for (size_t i = 0; i < r.ArraySize(); ++i) v.push_back(r.At(i).GetIntIn(lo, hi));
      if (count && v.size() != count)
        r.Fail("expected " + std::to_string(count) + " values (" + what + ")");
      c->*m = v;
    };
    f.value = [m](const T& c) { return Json(c.*m).dump(); };
    fields_.push_back(std::move(f));
    return std::move(*this);
  }
  // Marks the field declared last as required: reading fails without it.
  FieldTable&& Required() && {
    NMC_CHECK(!fields_.empty());
    fields_.back().required = true;
    fields_.back().info.range += fields_.back().info.range.empty() ? "required" : "; required";
    return std::move(*this);
  }
  // A key that may sit beside the fields in the same object (a checkpoint's
  // config keeps its vocabulary there) and is not read by this table.
  FieldTable&& Ignore(const char* key) && {
    ignored_.push_back(key);
    return std::move(*this);
  }
  // A check across fields, run after reading; `fail(field, what)` throws
  // naming that field (or the object with an empty field).
  using FailFn = std::function<void(const std::string& field, const std::string& what)>;
  FieldTable&& Check(std::function<void(const T&, const FailFn&)> check) && {
    checks_.push_back(std::move(check));
    return std::move(*this);
  }

  // Throws InputError naming `source` and the field when `c`, a struct
  // built in code rather than read, breaks a field's range or a check.
  void Validate(const T& c, const std::string& source) const { FromJson(JsonReader(ToJson(c), source)); }
  // The [lo, hi] of Int field `key`, for a command-line flag that sets it
  // (the flag then refuses what the table refuses, with the same bounds).
  std::pair<int64_t, int64_t> IntBounds(const std::string& key) const {
    const Field* f = Find(key);
    NMC_CHECK_MSG(f && f->int_bounds, name_ << " has no int field '" << key << "'");
    return *f->int_bounds;
  }

  // Every field of `c`.
  Json ToJson(const T& c) const {
    Json j = Json::object();
    for (const Field& f : fields_) f.write(c, &j);
    return j;
  }
  // `base` with the fields of `r` read over it: missing fields keep base's
  // values; a non-object, an unknown key, a mistyped or out-of-range value,
  // or a failed cross-field check throws InputError naming the source and
  // the field.
  T FromJson(const JsonReader& r, T base = T()) const {
    if (!r.json().is_object()) r.Fail("expected an object of " + noun_ + "s");
    for (auto it = r.json().begin(); it != r.json().end(); ++it) {
      const Field* f = Find(it.key());
      if (!f && std::find(ignored_.begin(), ignored_.end(), it.key()) != ignored_.end()) continue;
      if (!f) r.Field(it.key()).Fail("unknown " + noun_);
      f->read(r.Field(it.key()), &base);
    }
    for (const Field& f : fields_)
      if (f.required && !r.Has(f.info.name)) r.Field(f.info.name);  // fails: "not found"
    for (const auto& check : checks_)
      check(base, [&r](const std::string& field, const std::string& what) {
        if (field.empty()) r.Fail(what);
        ThrowInputError(r.source(), r.path().empty() ? field : r.path() + "." + field, what);
      });
    return base;
  }
  // The fields with the values of `defaults`, nested sections flattened to
  // "section.key".
  std::vector<FieldInfo> Info(const T& defaults = T()) const {
    std::vector<FieldInfo> out;
    AppendInfo(defaults, "", &out);
    return out;
  }
  void AppendInfo(const T& c, const std::string& prefix, std::vector<FieldInfo>* out) const {
    for (const Field& f : fields_) {
      if (f.section) {
        f.section(c, prefix + f.info.name + ".", out);
        continue;
      }
      FieldInfo i = f.info;
      i.name = prefix + i.name;
      i.value = f.value(c);
      out->push_back(std::move(i));
    }
  }

 private:
  struct Field {
    FieldInfo info;
    std::function<void(const T&, Json*)> write;
    std::function<void(const JsonReader&, T*)> read;
    std::function<std::string(const T&)> value;
    std::function<void(const T&, const std::string&, std::vector<FieldInfo>*)> section;
    bool required = false;
    std::optional<std::pair<int64_t, int64_t>> int_bounds;  // Int fields
  };
  Field Make(const char* key, std::string type, const char* help, std::string range) const {
    NMC_CHECK_MSG(!Find(key), name_ << " declares '" << key << "' twice");
    Field f;
    f.info = {key, std::move(type), "", std::move(range), help};
    return f;
  }
  const Field* Find(const std::string& key) const {
    for (const Field& f : fields_)
      if (f.info.name == key) return &f;
    return nullptr;
  }

  std::string name_, noun_;
  std::vector<Field> fields_;
  std::vector<std::string> ignored_;
  std::vector<std::function<void(const T&, const FailFn&)>> checks_;
};

// One settings table as `nmc settings` and the docs list it.
struct SettingsTable {
  std::string name;                    // "RlConfig"
  std::string where;                   // where it is set: "nmc train rl --set"
  std::vector<FieldInfo> fields;       // with the struct's defaults
  // Reads a JSON object of this struct (InputError naming the field) and
  // writes it back as the struct's ToJson does.
  std::function<Json(const JsonReader&)> round_trip;
};

// The entry of table `t` (a static table: it must outlive the entry).
template <typename T>
SettingsTable MakeSettingsTable(const FieldTable<T>& t, const std::string& where,
                                const T& defaults = T()) {
  const FieldTable<T>* table = &t;
  return {t.name(), where, t.Info(defaults),
          [table](const JsonReader& r) { return table->ToJson(table->FromJson(r)); }};
}

// The table of `tables` called `name`; else throws InputError naming
// `field` and the names there are.
const SettingsTable& FindSettingsTable(const std::vector<SettingsTable>& tables, const std::string& name,
                                       const std::string& field);

// `doc` with the text between each `<!-- settings:NAME -->` and the next
// `<!-- /settings -->` replaced by the Markdown table of NAME in `tables`;
// an unknown name throws InputError naming `source`.
std::string FillSettingsMarkers(const std::vector<SettingsTable>& tables, const std::string& doc,
                                const std::string& source);

}  // namespace nmc

#endif  // NMC_CORE_SETTINGS_H_
