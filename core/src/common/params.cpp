#include "sightline/common/params.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace sightline {

namespace {
std::vector<const ParamKeyBase*>& keyRegistry() {
  static std::vector<const ParamKeyBase*> keys;
  return keys;
}
const char* typeName(ParamType t) {
  switch (t) {
    case ParamType::Bool: return "bool";
    case ParamType::Int: return "int";
    case ParamType::Double: return "double";
    case ParamType::Choice: return "choice";
  }
  return "?";
}
}  // namespace

ParamKeyBase::ParamKeyBase(const char* key, ParamType type) : key_(key), type_(type) {
  keyRegistry().push_back(this);
}

const std::vector<const ParamKeyBase*>& declaredParamKeys() { return keyRegistry(); }

std::vector<std::string> checkDeclaredParamKeys(const ParamTable& table) {
  std::vector<std::string> errors;
  for (const ParamKeyBase* k : keyRegistry()) {
    const ParamSpec* s = table.find(k->key());
    if (!s) errors.push_back(std::string("parameter key '") + k->key() + "' is not in the table");
    else if (s->type != k->type())
      errors.push_back(std::string("parameter key '") + k->key() + "' is read as " + typeName(k->type()) +
                       " but declared " + typeName(s->type));
  }
  return errors;
}

ParamTable::ParamTable(std::vector<ParamSpec> specs) { add(specs); }

void ParamTable::add(const std::vector<ParamSpec>& specs) {
  for (const auto& s : specs) {
    if (find(s.key)) throw std::logic_error("duplicate parameter key: " + s.key);
    specs_.push_back(s);
  }
}

const ParamSpec* ParamTable::find(const std::string& key) const {
  const std::string k = canonicalKey(key);
  for (const auto& s : specs_)
    if (s.key == k) return &s;
  return nullptr;
}

void ParamTable::addRename(const std::string& oldKey, const std::string& newKey) {
  renames_[oldKey] = newKey;
}

void ParamTable::addRetired(const std::string& key) { retired_.insert(key); }

std::string ParamTable::canonicalKey(const std::string& key) const {
  auto it = renames_.find(key);
  return it == renames_.end() ? key : it->second;
}

ParamValues::ParamValues(const ParamTable* table) : table_(table) {
  if (!table_) return;
  for (const auto& s : table_->specs()) values_[s.key] = s.def;
}

double ParamValues::get(const std::string& key) const {
  auto it = values_.find(table_ ? table_->canonicalKey(key) : key);
  if (it == values_.end()) throw std::out_of_range("unknown parameter: " + key);
  return it->second;
}

std::string ParamValues::getChoice(const std::string& key) const {
  const ParamSpec* s = table_ ? table_->find(key) : nullptr;
  if (!s || s->type != ParamType::Choice) throw std::out_of_range("not a choice parameter: " + key);
  const int i = static_cast<int>(get(key));
  return (i >= 0 && i < static_cast<int>(s->choices.size())) ? s->choices[i] : std::string();
}

std::string ParamValues::set(const std::string& key, double value) {
  const ParamSpec* s = table_ ? table_->find(key) : nullptr;
  if (!s) return "unknown parameter '" + key + "'";
  if (!std::isfinite(value)) return "parameter '" + s->key + "': value is not a finite number";
  switch (s->type) {
    case ParamType::Bool:
      if (value != 0.0 && value != 1.0) return "parameter '" + s->key + "': expected true or false";
      break;
    case ParamType::Int:
    case ParamType::Choice:
      if (value != std::floor(value)) return "parameter '" + s->key + "': expected an integer";
      [[fallthrough]];
    case ParamType::Double:
      if (s->type == ParamType::Choice) {
        if (value < 0 || value >= static_cast<double>(s->choices.size()))
          return "parameter '" + s->key + "': choice index out of range";
      } else if (value < s->min || value > s->max) {
        std::ostringstream os;
        os << "parameter '" << s->key << "': " << value << " is outside [" << s->min << ", " << s->max
           << "]";
        return os.str();
      }
      break;
  }
  values_[s->key] = value;
  return {};
}

std::string ParamValues::setFromString(const std::string& key, const std::string& text) {
  const ParamSpec* s = table_ ? table_->find(key) : nullptr;
  if (!s) return "unknown parameter '" + key + "'";
  if (s->type == ParamType::Bool) {
    if (text == "true" || text == "1" || text == "on" || text == "yes") return set(key, 1);
    if (text == "false" || text == "0" || text == "off" || text == "no") return set(key, 0);
    return "parameter '" + s->key + "': expected true or false, got '" + text + "'";
  }
  if (s->type == ParamType::Choice) {
    for (size_t i = 0; i < s->choices.size(); ++i)
      if (s->choices[i] == text) return set(key, static_cast<double>(i));
    std::string all;
    for (const auto& c : s->choices) all += (all.empty() ? "" : ", ") + c;
    return "parameter '" + s->key + "': '" + text + "' is not one of " + all;
  }
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE)
    return "parameter '" + s->key + "': '" + text + "' is not a number";
  return set(key, v);
}

std::string ParamValues::applyAssignment(const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    return "expected key=value, got '" + assignment + "'";
  return setFromString(assignment.substr(0, eq), assignment.substr(eq + 1));
}

nlohmann::json ParamValues::toJson() const {
  nlohmann::json vals = nlohmann::json::object();
  if (table_) {
    for (const auto& s : table_->specs()) {
      const double v = values_.at(s.key);
      switch (s.type) {
        case ParamType::Bool: vals[s.key] = v != 0.0; break;
        case ParamType::Int: vals[s.key] = static_cast<long long>(v); break;
        case ParamType::Double: vals[s.key] = v; break;
        case ParamType::Choice: vals[s.key] = getChoice(s.key); break;
      }
    }
  }
  return {{"format", "sightline-preset"}, {"version", 1}, {"values", vals}};
}

std::string ParamValues::fromJson(const nlohmann::json& j) {
  if (!j.is_object()) return "preset: top level is not a JSON object";
  if (j.contains("format") && j["format"] != "sightline-preset")
    return "preset: 'format' is not \"sightline-preset\"";
  if (j.contains("version") && (!j["version"].is_number_integer() || j["version"].get<int>() > 1))
    return "preset: unsupported 'version'";
  if (!j.contains("values") || !j["values"].is_object()) return "preset: missing object 'values'";
  ParamValues next = *this;
  for (const auto& [key, v] : j["values"].items()) {
    if (table_ && table_->isRetired(key)) continue;
    std::string err;
    if (v.is_boolean()) err = next.set(key, v.get<bool>() ? 1.0 : 0.0);
    else if (v.is_number()) err = next.set(key, v.get<double>());
    else if (v.is_string()) err = next.setFromString(key, v.get<std::string>());
    else err = "parameter '" + key + "': unsupported JSON type";
    if (!err.empty()) return "preset: " + err;
  }
  *this = std::move(next);
  return {};
}

std::string ParamValues::loadPreset(const std::string& path) {
  std::ifstream in(path);
  if (!in) return "cannot open preset '" + path + "': " + std::strerror(errno);
  nlohmann::json j;
  try {
    in >> j;
  } catch (const std::exception& e) {
    return "preset '" + path + "' is not valid JSON: " + e.what();
  }
  // fromJson's messages start "preset: "; from a file, name the file instead.
  std::string err = fromJson(j);
  if (const std::string lead = "preset: "; err.rfind(lead, 0) == 0) err = "preset '" + path + "': " + err.substr(lead.size());
  return err;
}

std::string ParamValues::savePreset(const std::string& path) const {
  return writeFileAtomic(path, toJson().dump(2) + "\n");
}

std::string writeFileAtomic(const std::string& path, const std::string& data) {
  const std::string tmp = path + ".tmp~";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return "cannot write '" + tmp + "': " + std::strerror(errno);
    out << data;
    out.flush();
    if (!out) {
      std::remove(tmp.c_str());
      return "error while writing '" + tmp + "'";
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string err = std::strerror(errno);
    std::remove(tmp.c_str());
    return "cannot replace '" + path + "': " + err;
  }
  return {};
}

}  // namespace sightline
