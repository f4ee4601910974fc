#include "db/quantities.hpp"

#include <cctype>
#include <string_view>

namespace beamride::db {

namespace {

bool name_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.';
}

// Backtracking match of the pattern's rest p against the name's rest s.
bool match(std::string_view p, std::string_view s) {
  if (p.empty()) return s.empty();
  if (p.front() != '{') return !s.empty() && s.front() == p.front() && match(p.substr(1), s.substr(1));
  const std::size_t close = p.find('}');
  if (close == std::string_view::npos) return p == s;  // not a placeholder: literal
  const std::string_view inner = p.substr(1, close - 1), rest = p.substr(close + 1);
  if (inner == "n" || inner == "name") {
    auto ok = [&](char c) {
      return inner == "n" ? std::isdigit(static_cast<unsigned char>(c)) != 0 : name_char(c);
    };
    for (std::size_t k = 0; k < s.size() && ok(s[k]); ++k)
      if (match(rest, s.substr(k + 1))) return true;
    return false;
  }
  for (std::size_t start = 0; start <= inner.size();) {
    std::size_t bar = inner.find('|', start);
    if (bar == std::string_view::npos) bar = inner.size();
    const std::string_view alt = inner.substr(start, bar - start);
    if (s.substr(0, alt.size()) == alt && match(rest, s.substr(alt.size()))) return true;
    start = bar + 1;
  }
  return false;
}

}  // namespace

std::string to_string(Quantity::Type t) {
  switch (t) {
    case Quantity::Type::number:
      return "number";
    case Quantity::Type::text:
      return "text";
    case Quantity::Type::series:
      return "series";
  }
  return "number";
}

bool name_matches(const std::string& pattern, const std::string& name) {
  return match(pattern, name);
}

const Quantity* Quantities::find(Quantity::Type type, const std::string& name) const {
  for (const Quantity& q : list_)
    if (q.type == type && name_matches(q.name, name)) return &q;
  return nullptr;
}

}  // namespace beamride::db
