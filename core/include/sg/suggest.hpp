// "Did you mean ...?" for unknown keys and names in configs and scenarios.
#pragma once

#include <initializer_list>
#include <span>
#include <string>
#include <string_view>

namespace sg {

// The candidate nearest to `word` by edit distance, if it is near enough to be
// a plausible typo (at most a third of the word's length, at least 1); else "".
std::string nearest_name(std::string_view word, std::span<const std::string_view> candidates);
std::string nearest_name(std::string_view word, std::initializer_list<std::string_view> candidates);

// " (did you mean 'x'?)" or "" — ready to append to a message.
std::string did_you_mean(std::string_view word, std::span<const std::string_view> candidates);
std::string did_you_mean(std::string_view word, std::initializer_list<std::string_view> candidates);

}  // namespace sg
