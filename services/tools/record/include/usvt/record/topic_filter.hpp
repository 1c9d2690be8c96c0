#pragma once
// Which topics a recording or a replay takes: all, a list, and/or an ECMAScript regex matched against the
// whole topic name.

#include <regex>
#include <set>
#include <string>
#include <vector>

#include "usvt/common/status.hpp"

namespace usvt::record {

class TopicFilter {
 public:
  // `all`: every topic matches. A regex that does not compile is an error naming it.
  static Expected<TopicFilter> create(bool all, const std::vector<std::string>& topics,
                                      const std::string& regex) {
    TopicFilter filter;
    filter.all_ = all;
    filter.topics_.insert(topics.begin(), topics.end());
    if (!regex.empty()) {
      try {
        filter.pattern_ = std::regex(regex, std::regex::ECMAScript);
        filter.has_pattern_ = true;
      } catch (const std::regex_error& e) {
        return error(StatusCode::kInvalidArgument, "--regex '" + regex + "': " + e.what());
      }
    }
    return filter;
  }

  [[nodiscard]] bool matches(const std::string& topic) const {
    return all_ || topics_.count(topic) != 0 || (has_pattern_ && std::regex_match(topic, pattern_));
  }

 private:
  bool all_ = false;
  std::set<std::string> topics_;
  std::regex pattern_;
  bool has_pattern_ = false;
};

}  // namespace usvt::record
