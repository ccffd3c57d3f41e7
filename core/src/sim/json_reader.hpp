#pragma once
// Strict reading of scenario JSON: every value checked, every unknown
// (misspelt) key refused with its path. Internal to the sim module.
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

namespace sightline::sim::detail {

using json = nlohmann::json;

// Colours are written RGB in scenario files; the renderer uses BGR.
inline cv::Vec3f rgb(double r, double g, double b) {
  return {static_cast<float>(b), static_cast<float>(g), static_cast<float>(r)};
}

// No length, angle or speed of an indoor scene comes near this; 1e300 would
// pass as finite and then overflow the geometry (issue 12, bad-input corpus).
constexpr double kMaxMagnitude = 1e5;

inline double requireFinite(const json& v, const std::string& where) {
  if (!v.is_number()) throw std::runtime_error(where + " must be a number");
  const double d = v.get<double>();
  if (!std::isfinite(d)) throw std::runtime_error(where + " must be finite");
  if (std::fabs(d) > kMaxMagnitude) throw std::runtime_error(where + " must be within ±100000");
  return d;
}

inline std::string join(const std::string& where, const std::string& key) {
  return where.empty() ? key : where + "." + key;
}

// Reads one JSON object, remembering which keys were used so that unknown
// (misspelt) keys are refused with their name.
class ObjectReader {
 public:
  ObjectReader(const json& o, std::string where) : o_(o), where_(std::move(where)) {
    if (!o_.is_object()) throw std::runtime_error((where_.empty() ? "scenario" : where_) + " must be an object");
  }
  ~ObjectReader() = default;
  bool has(const std::string& key) const { return o_.contains(key); }
  const json* get(const std::string& key) {
    used_.push_back(key);
    auto it = o_.find(key);
    return it == o_.end() ? nullptr : &*it;
  }
  std::string path(const std::string& key) const { return join(where_, key); }
  double num(const std::string& key, double def) {
    const json* v = get(key);
    return v ? requireFinite(*v, path(key)) : def;
  }
  double positive(const std::string& key, double def) {
    const double d = num(key, def);
    if (!(d > 0)) throw std::runtime_error(path(key) + " must be positive");
    return d;
  }
  double nonNegative(const std::string& key, double def) {
    const double d = num(key, def);
    if (d < 0) throw std::runtime_error(path(key) + " must not be negative");
    return d;
  }
  double range(const std::string& key, double def, double lo, double hi) {
    const double d = num(key, def);
    if (d < lo || d > hi) {
      std::ostringstream m;
      m << path(key) << " must be in " << lo << ".." << hi;
      throw std::runtime_error(m.str());
    }
    return d;
  }
  int integer(const std::string& key, int def, int lo, int hi) {
    const json* v = get(key);
    if (!v) return def;
    if (!v->is_number_integer() || v->get<long long>() < lo || v->get<long long>() > hi) {
      std::ostringstream m;
      m << path(key) << " must be an integer in " << lo << ".." << hi;
      throw std::runtime_error(m.str());
    }
    return static_cast<int>(v->get<long long>());
  }
  bool boolean(const std::string& key, bool def) {
    const json* v = get(key);
    if (!v) return def;
    if (!v->is_boolean()) throw std::runtime_error(path(key) + " must be true or false");
    return v->get<bool>();
  }
  std::string string(const std::string& key, const std::string& def) {
    const json* v = get(key);
    if (!v) return def;
    if (!v->is_string()) throw std::runtime_error(path(key) + " must be a string");
    return v->get<std::string>();
  }
  std::vector<double> numbers(const std::string& key, size_t n, bool required) {
    const json* v = get(key);
    if (!v) {
      if (required) throw std::runtime_error(path(key) + " is missing");
      return {};
    }
    if (!v->is_array() || v->size() != n)
      throw std::runtime_error(path(key) + " must be an array of " + std::to_string(n) + " numbers");
    std::vector<double> out;
    for (size_t i = 0; i < n; ++i) out.push_back(requireFinite((*v)[i], path(key) + "[" + std::to_string(i) + "]"));
    return out;
  }
  Eigen::Vector2d point(const std::string& key) {
    const auto p = numbers(key, 2, true);
    return {p[0], p[1]};
  }
  cv::Vec3f colour(const std::string& key, const cv::Vec3f& def) {
    const auto c = numbers(key, 3, false);
    if (c.empty()) return def;
    for (double x : c)
      if (x < 0 || x > 1) throw std::runtime_error(path(key) + " must be [r, g, b] with values in 0..1");
    return rgb(c[0], c[1], c[2]);
  }
  // Call after reading: refuses keys that were not asked for.
  void finish() const {
    for (auto it = o_.begin(); it != o_.end(); ++it) {
      bool known = it.key() == "comment";  // free text for the reader of the file
      for (const auto& k : used_) known = known || k == it.key();
      if (!known) throw std::runtime_error("unknown field " + path(it.key()));
    }
  }

 private:
  const json& o_;
  std::string where_;
  std::vector<std::string> used_;
};

template <typename F>
void forEachIn(ObjectReader& r, const std::string& key, F&& f) {
  const json* arr = r.get(key);
  if (!arr) return;
  if (!arr->is_array()) throw std::runtime_error(key + " must be an array");
  for (size_t i = 0; i < arr->size(); ++i) {
    ObjectReader item((*arr)[i], key + "[" + std::to_string(i) + "]");
    f(item);
    item.finish();
  }
}


}  // namespace sightline::sim::detail
