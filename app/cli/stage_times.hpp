#pragma once
// Per-stage timings collected over a run, in the order the stages first
// appeared, summarised as medians (summary.json's "median_ms").
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "sightline/common/stats.hpp"

namespace sightline::cli {

class StageTimes {
 public:
  void add(const std::vector<std::pair<std::string, double>>& timings_ms) {
    for (const auto& [stage, ms] : timings_ms) {
      if (!ms_.count(stage)) order_.push_back(stage);
      ms_[stage].push_back(ms);
    }
  }
  double median(const std::string& stage) const {
    const auto it = ms_.find(stage);
    return it == ms_.end() ? 0.0 : sightline::median(it->second);
  }
  nlohmann::json medians() const {
    nlohmann::json j = nlohmann::json::object();
    for (const auto& s : order_) j[s] = median(s);
    return j;
  }

 private:
  std::map<std::string, std::vector<double>> ms_;
  std::vector<std::string> order_;
};

}  // namespace sightline::cli
