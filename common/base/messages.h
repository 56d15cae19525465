// Helpers for the messages of bad input, shared by every reader (scene.json, OBJ/MTL, the
// viewer's scripts, the JSON inputs of variants and projectors).
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace ca {

// "name" with its double quotes, for names inside messages.
std::string quote(std::string_view s);
// Up to `digits` significant digits: 1.3, 1e-15, 0.0004. The default keeps what a user typed;
// derived values read better with 4.
std::string format_number(double v, int digits = 10);
std::string join(const std::vector<std::string>& items, std::string_view separator = ", ");
// " (did you mean \"scale\"?)" when one candidate is a near miss (a typo or a case
// difference), else "".
std::string did_you_mean(std::string_view name, const std::vector<std::string>& candidates);

}  // namespace ca
