#include "cache/record_octree.h"

#include <algorithm>
#include <cmath>

namespace kiln {

namespace {
constexpr int kMaxDepth = 24;
}

RecordOctree::RecordOctree(const Vec3& lo, const Vec3& hi) : root_(std::make_unique<Node>()) {
  root_->centre = (lo + hi) * 0.5f;
  // A cube a little larger than the box, so points on its faces lie inside.
  root_->half = 0.5f * maxComponent(hi - lo) * 1.01f + 1e-4f;
}

int RecordOctree::childIndex(const Node& n, const Vec3& p) {
  return (p.x > n.centre.x ? 1 : 0) | (p.y > n.centre.y ? 2 : 0) | (p.z > n.centre.z ? 4 : 0);
}

void RecordOctree::insert(uint32_t id, const Vec3& p, float reach) {
  std::unique_lock lock(*mutex_);
  Node* n = root_.get();
  // Records outside the root (a point past the scene's bounds by rounding)
  // stay at the root, which every lookup visits.
  const bool inside = inBox(p, n->centre, n->half);
  for (int depth = 0; inside && depth < kMaxDepth && n->half * 0.5f >= reach; ++depth) {
    const int c = childIndex(*n, p);
    if (!n->child[c]) {
      auto child = std::make_unique<Node>();
      const float h = n->half * 0.5f;
      child->half = h;
      child->centre = n->centre + Vec3(c & 1 ? h : -h, c & 2 ? h : -h, c & 4 ? h : -h);
      n->child[c] = std::move(child);
    }
    n = n->child[c].get();
  }
  n->ids.push_back(id);
}

void RecordOctree::sortNode(Node& n) {
  std::sort(n.ids.begin(), n.ids.end());
  for (auto& c : n.child)
    if (c) sortNode(*c);
}

void RecordOctree::canonicalize() {
  std::unique_lock lock(*mutex_);
  if (root_) sortNode(*root_);
}

}  // namespace kiln
