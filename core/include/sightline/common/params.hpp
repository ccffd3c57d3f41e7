#pragma once
// Parameters are declared once (ParamSpec) and everything else — sliders,
// presets, `--set key=value`, validation — is derived from the table.
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace sightline {

enum class ParamType { Bool, Int, Double, Choice };

struct ParamSpec {
  std::string key;    // "colour.threshold"; the prefix before '.' names the stage
  std::string label;  // shown next to the slider
  std::string unit;   // "px", "m", "" ...
  ParamType type = ParamType::Double;
  double def = 0, min = 0, max = 1, step = 0.01;
  std::string help;
  std::string group;                 // GUI group box title
  std::vector<std::string> choices;  // for ParamType::Choice; value = index
};

// A table of specs; modules contribute theirs and the pipeline concatenates them.
class ParamTable {
 public:
  ParamTable() = default;
  explicit ParamTable(std::vector<ParamSpec> specs);
  void add(const std::vector<ParamSpec>& specs);  // throws on duplicate key
  const std::vector<ParamSpec>& specs() const { return specs_; }
  const ParamSpec* find(const std::string& key) const;
  // Old key -> new key, so presets written by older versions still load.
  void addRename(const std::string& oldKey, const std::string& newKey);
  std::string canonicalKey(const std::string& key) const;
  // A key that no longer exists: presets that still carry it load, its value is ignored.
  void addRetired(const std::string& key);
  bool isRetired(const std::string& key) const { return retired_.count(key) != 0; }

 private:
  std::vector<ParamSpec> specs_;
  std::map<std::string, std::string> renames_;
  std::set<std::string> retired_;
};

// A typed reference to a parameter, declared once at namespace scope next to
// the code that reads it (`const DoubleParam kThreshold{"fusion.threshold"};`).
// Every key registers itself, and a test checks each one against the built-in
// table (exists, right type), so a typo in a key fails a test, not a frame.
class ParamKeyBase {
 public:
  ParamKeyBase(const char* key, ParamType type);
  ParamKeyBase(const ParamKeyBase&) = delete;
  ParamKeyBase& operator=(const ParamKeyBase&) = delete;
  const char* key() const { return key_; }
  ParamType type() const { return type_; }

 private:
  const char* key_;
  ParamType type_;
};
template <ParamType T>
class ParamKey final : public ParamKeyBase {
 public:
  explicit ParamKey(const char* key) : ParamKeyBase(key, T) {}
};
using DoubleParam = ParamKey<ParamType::Double>;
using IntParam = ParamKey<ParamType::Int>;
using BoolParam = ParamKey<ParamType::Bool>;
using ChoiceParam = ParamKey<ParamType::Choice>;

// Every ParamKey constructed so far (namespace-scope keys of the linked code).
const std::vector<const ParamKeyBase*>& declaredParamKeys();
// One message per declared key that `table` lacks or declares with another
// type; empty when all resolve.
std::vector<std::string> checkDeclaredParamKeys(const ParamTable& table);

// A snapshot of values for a table. Copyable; the pipeline takes a copy per frame.
class ParamValues {
 public:
  ParamValues() = default;
  explicit ParamValues(const ParamTable* table);  // all defaults

  const ParamTable* table() const { return table_; }
  double get(const std::string& key) const;  // throws std::out_of_range for unknown key
  int getInt(const std::string& key) const { return static_cast<int>(get(key)); }
  bool getBool(const std::string& key) const { return get(key) != 0.0; }
  std::string getChoice(const std::string& key) const;
  // Typed access through declared keys.
  double get(const DoubleParam& k) const { return get(std::string(k.key())); }
  int get(const IntParam& k) const { return getInt(k.key()); }
  bool get(const BoolParam& k) const { return getBool(k.key()); }
  std::string get(const ChoiceParam& k) const { return getChoice(k.key()); }
  int index(const ChoiceParam& k) const { return getInt(k.key()); }

  // Validate then apply. Returns an error message naming the key, or empty
  // string on success; on error the previous value stays.
  std::string set(const std::string& key, double value);
  // Parse text according to the spec type ("true", "3", "0.5", choice name).
  std::string setFromString(const std::string& key, const std::string& text);
  // "key=value" as given on the command line.
  std::string applyAssignment(const std::string& assignment);

  // Presets: {"format":"sightline-preset","version":1,"values":{key:value}}.
  nlohmann::json toJson() const;
  // Applies all values or none; error message on failure.
  std::string fromJson(const nlohmann::json& j);
  std::string loadPreset(const std::string& path);
  std::string savePreset(const std::string& path) const;  // atomic (temp + rename)

  const std::map<std::string, double>& values() const { return values_; }
  bool operator==(const ParamValues& o) const { return values_ == o.values_; }

 private:
  const ParamTable* table_ = nullptr;
  std::map<std::string, double> values_;
};

// Writes `data` to `path` atomically: a temp file in the same folder, then rename.
// Returns an error message or empty string.
std::string writeFileAtomic(const std::string& path, const std::string& data);

}  // namespace sightline
