#include "render/core/plugin_table.h"

#include <algorithm>

namespace kiln {

namespace {
// Edit distance with adjacent transpositions (optimal string alignment),
// case-insensitive: a typo's usual shapes.
size_t editDistance(const std::string& a, const std::string& b) {
  auto lower = [](char c) { return char(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c); };
  const size_t n = a.size(), m = b.size();
  std::vector<std::vector<size_t>> d(n + 1, std::vector<size_t>(m + 1));
  for (size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (size_t i = 1; i <= n; ++i)
    for (size_t j = 1; j <= m; ++j) {
      const bool same = lower(a[i - 1]) == lower(b[j - 1]);
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (same ? 0 : 1)});
      if (i > 1 && j > 1 && lower(a[i - 1]) == lower(b[j - 2]) &&
          lower(a[i - 2]) == lower(b[j - 1]))
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[n][m];
}
}  // namespace

std::string nearestName(const std::string& name, const std::vector<std::string>& known) {
  // One or two letters say too little to guess from.
  if (name.size() <= 2) return "";
  std::string best;
  size_t bestDistance = 0;
  for (const std::string& k : known) {
    const size_t d = editDistance(name, k);
    if (best.empty() || d < bestDistance) {
      best = k;
      bestDistance = d;
    }
  }
  // A third of the longer name's letters may differ; a prefix also counts
  // ("strat" for "stratified").
  const size_t allowed = std::max<size_t>(1, std::max(name.size(), best.size()) / 3);
  if (best.empty()) return "";
  if (bestDistance <= allowed) return best;
  for (const std::string& k : known)
    if (name.size() >= 3 && k.compare(0, name.size(), name) == 0) return k;
  return "";
}

std::string unknownNameMessage(const std::string& kind, const std::string& name,
                               const std::vector<std::string>& known) {
  std::string message = "unknown " + kind + " \"" + name + "\"";
  const std::string nearest = nearestName(name, known);
  if (!nearest.empty()) message += "; did you mean \"" + nearest + "\"?";
  std::string list;
  for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
  return message + (nearest.empty() ? "; " : " ") + "Kiln has " + list;
}

}  // namespace kiln
