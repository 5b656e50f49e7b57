// The spatial index over record spheres (Ward 1988's octree): a record lives
// in the deepest node that holds its centre and is at least as wide as its
// reach, so a lookup visits only nodes whose box, grown by its own half
// width, holds the query point. Insertion may run on many threads at once;
// canonicalize() then orders every node's records by id, so lookups add
// records up in the same order however the insertions interleaved.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <mutex>
#include <shared_mutex>
#include <vector>

#include "render/core/math.h"

namespace kiln {

class RecordOctree {
 public:
  RecordOctree(const Vec3& lo, const Vec3& hi);

  // Thread-safe. `reach`: the farthest distance at which the record counts.
  void insert(uint32_t id, const Vec3& p, float reach);
  void canonicalize();
  // Calls visit(id) for every record whose node may reach q (a superset of
  // the records that do). Safe alongside insert().
  template <class F>
  void forEachNear(const Vec3& q, F&& visit) const {
    std::shared_lock lock(*mutex_, std::defer_lock);
    if (!frozen_) lock.lock();
    if (root_) near(*root_, q, visit);
  }
  // Every record whose centre may lie within `radius` of c (a superset).
  template <class F>
  void forEachWithin(const Vec3& c, float radius, F&& visit) const {
    std::shared_lock lock(*mutex_, std::defer_lock);
    if (!frozen_) lock.lock();
    if (root_) within(*root_, c, radius, visit);
  }
  // No more insertions (insert() after this is a bug): lookups then skip the
  // lock, the render's case.
  void freeze() { frozen_ = true; }

 private:
  struct Node {
    Vec3 centre;
    float half = 0;
    std::vector<uint32_t> ids;
    std::array<std::unique_ptr<Node>, 8> child;
  };
  static int childIndex(const Node& n, const Vec3& p);
  template <class F>
  static void near(const Node& n, const Vec3& q, F& visit) {
    for (uint32_t id : n.ids) visit(id);
    for (const auto& c : n.child) {
      // Records in c have centres inside c and reach at most c's half width.
      if (c && inBox(q, c->centre, 2 * c->half)) near(*c, q, visit);
    }
  }
  template <class F>
  static void within(const Node& n, const Vec3& c, float r, F& visit) {
    for (uint32_t id : n.ids) visit(id);
    for (const auto& ch : n.child)
      if (ch && inBox(c, ch->centre, ch->half + r)) within(*ch, c, r, visit);
  }
  static bool inBox(const Vec3& q, const Vec3& centre, float half) {
    return std::fabs(q.x - centre.x) <= half && std::fabs(q.y - centre.y) <= half &&
           std::fabs(q.z - centre.z) <= half;
  }
  static void sortNode(Node& n);

  std::unique_ptr<Node> root_;
  bool frozen_ = false;
  // Behind a pointer so that the octree can be moved.
  std::unique_ptr<std::shared_mutex> mutex_ = std::make_unique<std::shared_mutex>();
};

}  // namespace kiln
