// Wildcard matching for parameter names and key paths: '*' matches any run of characters,
// '?' one character; everything else, brackets included ("mass[1].q"), is literal.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace sublens::core {

inline bool glob_match(std::string_view pattern, std::string_view text) {
  std::size_t p = 0, t = 0, star = std::string_view::npos, resume = 0;
  while (t < text.size()) {
    if (p < pattern.size() && (pattern[p] == '?' || pattern[p] == text[t])) {
      ++p;
      ++t;
    } else if (p < pattern.size() && pattern[p] == '*') {
      star = p++;
      resume = t;
    } else if (star != std::string_view::npos) {
      p = star + 1;
      t = ++resume;
    } else {
      return false;
    }
  }
  while (p < pattern.size() && pattern[p] == '*') ++p;
  return p == pattern.size();
}

// True when any of `patterns` matches `text`.
inline bool glob_match_any(const std::vector<std::string>& patterns, std::string_view text) {
  for (const auto& pattern : patterns) {
    if (glob_match(pattern, text)) return true;
  }
  return false;
}

}  // namespace sublens::core
