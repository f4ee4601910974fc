#include "optimizers/nearest_names.hpp"

#include <algorithm>
#include <cctype>
#include <utility>

namespace beamride::opt {

namespace {
std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}
constexpr std::size_t kMaxLength = 64;  // longer input is no typo of a name
}  // namespace

int edit_distance(const std::string& a_in, const std::string& b_in) {
  const std::string a = lower(a_in), b = lower(b_in);
  const std::size_t n = a.size(), m = b.size();
  // three rows of the dynamic programme: d[i-2], d[i-1], d[i]
  std::vector<int> before(m + 1), previous(m + 1), row(m + 1);
  for (std::size_t j = 0; j <= m; ++j) previous[j] = int(j);
  for (std::size_t i = 1; i <= n; ++i) {
    row[0] = int(i);
    for (std::size_t j = 1; j <= m; ++j) {
      const int cost = a[i - 1] == b[j - 1] ? 0 : 1;
      row[j] = std::min({previous[j] + 1, row[j - 1] + 1, previous[j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        row[j] = std::min(row[j], before[j - 2] + 1);
    }
    std::swap(before, previous);
    std::swap(previous, row);
  }
  return previous[m];
}

std::vector<std::string> nearest_names(const std::string& name, const std::vector<std::string>& allowed) {
  if (name.empty() || name.size() > kMaxLength) return {};
  const std::string n = lower(name);
  std::vector<std::pair<int, std::size_t>> near;  // (rank, position in allowed)
  for (std::size_t k = 0; k < allowed.size(); ++k) {
    const std::string a = lower(allowed[k]);
    if (a == n || a.size() > kMaxLength) continue;
    const std::size_t shorter = std::min(n.size(), a.size()), longer = std::max(n.size(), a.size());
    const int d = longer - shorter > 2 ? 3 : edit_distance(n, a);  // at least the difference in length
    const bool prefix = shorter >= 3 && (a.starts_with(n) || n.starts_with(a));
    if ((d <= 2 && std::size_t(d) < n.size()) || prefix) near.emplace_back(prefix ? std::min(d, 3) : d, k);
  }
  std::stable_sort(near.begin(), near.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  std::vector<std::string> out;
  for (const auto& [rank, k] : near)
    if (out.size() < 3) out.push_back(allowed[k]);
  return out;
}

std::string did_you_mean(const std::string& name, const std::vector<std::string>& allowed) {
  const std::vector<std::string> near = nearest_names(name, allowed);
  if (near.empty()) return "";
  std::string s = " (did you mean ";
  for (std::size_t k = 0; k < near.size(); ++k)
    s += (k == 0 ? "" : k + 1 == near.size() ? " or " : ", ") + ("\"" + near[k] + "\"");
  return s + "?)";
}

}  // namespace beamride::opt
