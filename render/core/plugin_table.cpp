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

std::string joinNames(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

std::string nearestName(const std::string& name, const std::vector<std::string>& known) {
  // One or two letters say too little to guess from.
  if (name.size() <= 2 || known.empty()) return "";
  const std::string* best = &known.front();
  size_t bestDistance = editDistance(name, *best);
  for (const std::string& k : known)
    if (const size_t d = editDistance(name, k); d < bestDistance) best = &k, bestDistance = d;
  // A third of the longer name's letters may differ; a prefix also counts
  // ("strat" for "stratified").
  if (bestDistance <= std::max<size_t>(1, std::max(name.size(), best->size()) / 3)) return *best;
  for (const std::string& k : known)
    if (k.compare(0, name.size(), name) == 0) return k;
  return "";
}

std::string didYouMean(const std::string& name, const std::vector<std::string>& known) {
  const std::string nearest = nearestName(name, known);
  return nearest.empty() ? "" : "; did you mean \"" + nearest + "\"?";
}

std::string unknownNameMessage(const std::string& kind, const std::string& name,
                               const std::vector<std::string>& known) {
  const std::string hint = didYouMean(name, known);
  return "unknown " + kind + " \"" + name + "\"" + hint + (hint.empty() ? "; " : " ") +
         "Kiln has " + joinNames(known);
}

}  // namespace kiln
