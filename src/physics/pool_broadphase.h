// pool_broadphase.h: Bullet's dynamic AABB tree broadphase (btDbvtBroadphase, Bullet 3.24) with
// its proxies and tree nodes taken from fixed arrays of its own instead of the heap.
//
// Why: a body joins and leaves the world inside dr_step (the ground near touchdown, the locked
// body at each lock, the vehicle's bodies back at each unlock). Bullet allocates a proxy and two
// tree nodes for each join and frees them at each leave, and every proxy moves from the dynamic
// tree to the fixed one when it has not moved for a stage cycle, which frees and allocates its
// nodes again. Here those come from free lists over arrays sized for the rig (kProxies, twice as
// many nodes), so the step loop allocates nothing (test_noalloc).
//
// What is Bullet's code, step for step: createProxy, destroyProxy, setAabb and collide (with
// calculateOverlappingPairs) are copies of Bullet 3.24's with the tree's insert and remove
// routed through the pool (tree_insert, tree_remove: copies of btDbvt::insert and
// btDbvt::remove with their static helpers insertleaf and removeleaf); the same leaves,
// volumes, stages and pairs in the same order. Bullet's own btDbvt::update (a moving proxy, the
// incremental optimisation) is called as it is: it frees a node into btDbvt::m_free and takes
// the same node back at once, and m_free is empty whenever it runs here, so it never hands a
// pooled node to the heap. Where the nodes lie in memory does not matter: btDbvt's incremental
// optimisation (its static sort) swaps a node with its parent when the parent lies at the
// higher address, but it swaps the node objects, not the tree: every position keeps its
// children in order and its volume. dr_phys_check_broadphase runs random proxies through this
// broadphase and Bullet's side by side and compares both trees, node by node, and the pairs
// in order after every operation; test_bullet_mirrors, nine kinds of trial against Bullet's
// code; test_reuse, a reused world against a new one.
//
// Switched with the other mirrors (dr_phys_set_bullet_mirrors): the switch takes effect when
// the broadphase holds no proxy (a pooled proxy must never reach Bullet's btAlignedFree).
// Bullet 3.24 is under the zlib licence: altered copies, marked as such here.
#ifndef DR_POOL_BROADPHASE_H
#define DR_POOL_BROADPHASE_H

#include <BulletCollision/BroadphaseCollision/btDbvtBroadphase.h>

#include <new>

#include "../dr_assert.h"

class PoolBroadphase : public btDbvtBroadphase {
 public:
  // proxies alive at once: the vehicle's bodies (at most 8), the locked body and the ground
  static constexpr int kProxies = 12;
  static constexpr int kNodes = 2 * kProxies;  // a tree of n leaves has 2n - 1 nodes

  static constexpr int kPairs = 16;            // pairs at once: the proxies against the ground

  PoolBroadphase() {
    reset_pools();
    size_pair_cache();
    size_stacks();
  }
  ~PoolBroadphase() override {
    // the world removes every body before it goes; a pooled node must not reach btDbvt's clear
    DR_ASSERT(live_ == 0 || !pooled_);
  }
  PoolBroadphase(const PoolBroadphase &) = delete;
  PoolBroadphase &operator=(const PoolBroadphase &) = delete;

  // the pools on or off (off: Bullet's own code); takes effect when no proxy is alive
  void set_pooled(bool on) {
    pooled_next_ = on;
    if (live_ == 0) adopt_mode();
  }
  int free_nodes() const { return n_free_nodes_; }      // for dr_phys_check_broadphase
  int free_proxies() const { return n_free_proxies_; }

  btBroadphaseProxy *createProxy(const btVector3 &aabbMin, const btVector3 &aabbMax, int shapeType, void *userPtr,
                                 int collisionFilterGroup, int collisionFilterMask, btDispatcher *dispatcher) override {
    if (live_ == 0) adopt_mode();
    live_++;
    if (!pooled_)
      return btDbvtBroadphase::createProxy(aabbMin, aabbMax, shapeType, userPtr, collisionFilterGroup,
                                           collisionFilterMask, dispatcher);
    DR_ASSERT(n_free_proxies_ > 0);  // more bodies than a rig has
    btDbvtProxy *proxy = new (free_proxies_[--n_free_proxies_])
        btDbvtProxy(aabbMin, aabbMax, userPtr, collisionFilterGroup, collisionFilterMask);
    btDbvtAabbMm aabb = btDbvtVolume::FromMM(aabbMin, aabbMax);
    proxy->stage = m_stageCurrent;
    proxy->m_uniqueId = ++m_gid;
    proxy->leaf = tree_insert(m_sets[0], aabb, proxy);
    list_append(proxy, m_stageRoots[m_stageCurrent]);
    if (!m_deferedcollide) {
      TreeCollider collider(this);
      collider.proxy = proxy;
      m_sets[0].collideTV(m_sets[0].m_root, aabb, collider);
      m_sets[1].collideTV(m_sets[1].m_root, aabb, collider);
    }
    return proxy;
  }

  void destroyProxy(btBroadphaseProxy *absproxy, btDispatcher *dispatcher) override {
    DR_ASSERT(live_ > 0);
    live_--;
    if (!pooled_) {
      btDbvtBroadphase::destroyProxy(absproxy, dispatcher);
      return;
    }
    btDbvtProxy *proxy = static_cast<btDbvtProxy *>(absproxy);
    if (proxy->stage == STAGECOUNT) tree_remove(m_sets[1], proxy->leaf);
    else tree_remove(m_sets[0], proxy->leaf);
    list_remove(proxy, m_stageRoots[proxy->stage]);
    m_paircache->removeOverlappingPairsContainingProxy(proxy, dispatcher);
    free_proxies_[n_free_proxies_++] = reinterpret_cast<ProxySlot *>(proxy);
    m_needcleanup = true;
  }

  void setAabb(btBroadphaseProxy *absproxy, const btVector3 &aabbMin, const btVector3 &aabbMax,
               btDispatcher *dispatcher) override {
    if (!pooled_) {
      btDbvtBroadphase::setAabb(absproxy, aabbMin, aabbMax, dispatcher);
      return;
    }
    btDbvtProxy *proxy = static_cast<btDbvtProxy *>(absproxy);
    ATTRIBUTE_ALIGNED16(btDbvtVolume) aabb = btDbvtVolume::FromMM(aabbMin, aabbMax);
    bool docollide = false;
    if (proxy->stage == STAGECOUNT) {  // fixed -> dynamic set
      tree_remove(m_sets[1], proxy->leaf);
      proxy->leaf = tree_insert(m_sets[0], aabb, proxy);
      docollide = true;
    } else {  // dynamic set
      ++m_updates_call;
      if (Intersect(proxy->leaf->volume, aabb)) {  // moving
        const btVector3 delta = aabbMin - proxy->m_aabbMin;
        btVector3 velocity(((proxy->m_aabbMax - proxy->m_aabbMin) / 2) * m_prediction);
        if (delta[0] < 0) velocity[0] = -velocity[0];
        if (delta[1] < 0) velocity[1] = -velocity[1];
        if (delta[2] < 0) velocity[2] = -velocity[2];
        if (m_sets[0].update(proxy->leaf, aabb, velocity, gDbvtMargin)) {
          ++m_updates_done;
          docollide = true;
        }
      } else {  // teleporting
        m_sets[0].update(proxy->leaf, aabb);
        ++m_updates_done;
        docollide = true;
      }
    }
    list_remove(proxy, m_stageRoots[proxy->stage]);
    proxy->m_aabbMin = aabbMin;
    proxy->m_aabbMax = aabbMax;
    proxy->stage = m_stageCurrent;
    list_append(proxy, m_stageRoots[m_stageCurrent]);
    if (docollide) {
      m_needcleanup = true;
      if (!m_deferedcollide) {
        TreeCollider collider(this);
        m_sets[1].collideTTpersistentStack(m_sets[1].m_root, proxy->leaf, collider);
        m_sets[0].collideTTpersistentStack(m_sets[0].m_root, proxy->leaf, collider);
      }
    }
  }

  void calculateOverlappingPairs(btDispatcher *dispatcher) override {
    if (!pooled_) {
      btDbvtBroadphase::calculateOverlappingPairs(dispatcher);
      return;
    }
    collide_pooled(dispatcher);
    performDeferredRemoval(dispatcher);
  }

  // Bullet's resetPool (an empty broadphase back to its constructed state); its btDbvt::clear
  // frees the trees' traversal stacks, which are sized again here, outside the step loop, and
  // the pools go back to their first order
  void resetPool(btDispatcher *dispatcher) override {
    bool empty = m_sets[0].m_leaves + m_sets[1].m_leaves == 0;
    if (pooled_ && empty)
      for (btDbvt &t : m_sets) DR_ASSERT(t.m_root == nullptr && t.m_free == nullptr);  // nothing pooled reaches clear
    btDbvtBroadphase::resetPool(dispatcher);
    if (!pooled_ || !empty) return;
    size_stacks();
    reset_pools();
  }

 private:
  struct alignas(16) ProxySlot {
    unsigned char bytes[sizeof(btDbvtProxy)];
  };
  ProxySlot proxies_[kProxies];
  ProxySlot *free_proxies_[kProxies];
  int n_free_proxies_ = 0;
  btDbvtNode nodes_[kNodes];
  btDbvtNode *free_nodes_[kNodes];
  int n_free_nodes_ = 0;
  int live_ = 0;             // proxies alive (either kind)
  bool pooled_ = true;       // the proxies alive (or the next ones) come from the pools
  bool pooled_next_ = true;  // set_pooled's wish, taken up when no proxy is alive

  // set_pooled's wish, with no proxy alive (empty trees). Bullet's remove leaves a freed node in
  // each tree's m_free, which its next node would take: freed here when the pools take over, so
  // that m_free is empty whenever Bullet's btDbvt::update runs on pooled nodes (see the top)
  void adopt_mode() {
    DR_ASSERT(live_ == 0);
    if (pooled_next_ == pooled_) return;
    if (pooled_next_) {
      for (btDbvt &t : m_sets) {
        DR_ASSERT(t.m_root == nullptr);
        btAlignedFree(t.m_free);
        t.m_free = nullptr;
      }
      size_stacks();  // Bullet's resetPool freed them
    }
    pooled_ = pooled_next_;
  }

  // the trees' traversal stacks, which their first pair test would size to this inside dr_step
  void size_stacks() {
    for (btDbvt &t : m_sets) t.m_stkStack.reserve(btDbvt::DOUBLE_STACKSIZE);
  }

  // Bullet's pair cache grows its pair array and hash table as pairs come, i.e. inside dr_step;
  // here they grow once, at construction, to kPairs: pairs made and removed again between
  // stand-in proxies (the cache's public interface), which leaves the cache empty as a new one,
  // with room. Its size sets only the width of the lookup's hash, not the pairs' order.
  void size_pair_cache() {
    btBroadphaseProxy stand_in[kPairs + 1];
    for (int i = 0; i <= kPairs; i++) {
      stand_in[i].m_uniqueId = i + 1;
      stand_in[i].m_collisionFilterGroup = stand_in[i].m_collisionFilterMask = -1;
    }
    for (int i = 1; i <= kPairs; i++) m_paircache->addOverlappingPair(&stand_in[0], &stand_in[i]);
    for (int i = kPairs; i >= 1; i--) m_paircache->removeOverlappingPair(&stand_in[0], &stand_in[i], nullptr);
    DR_ASSERT(m_paircache->getNumOverlappingPairs() == 0 &&
              m_paircache->getOverlappingPairArray().capacity() >= kPairs);
  }

  // the pools full, handing out their slots in ascending address order
  void reset_pools() {
    DR_ASSERT(live_ == 0);
    n_free_proxies_ = kProxies;
    for (int i = 0; i < kProxies; i++) free_proxies_[i] = &proxies_[kProxies - 1 - i];
    n_free_nodes_ = kNodes;
    for (int i = 0; i < kNodes; i++) free_nodes_[i] = &nodes_[kNodes - 1 - i];
  }

  // btDbvtBroadphase.cpp's tree collider: a pair for each two leaves of different proxies
  // (Bullet's build leaves DBVT_BP_SORTPAIRS undefined: no reordering by id here or in collide)
  struct TreeCollider : btDbvt::ICollide {
    btDbvtBroadphase *pbp;
    btDbvtProxy *proxy = nullptr;
    explicit TreeCollider(btDbvtBroadphase *p) : pbp(p) {}
    void Process(const btDbvtNode *na, const btDbvtNode *nb) {
      if (na != nb) {
        btDbvtProxy *pa = static_cast<btDbvtProxy *>(na->data);
        btDbvtProxy *pb = static_cast<btDbvtProxy *>(nb->data);
        pbp->m_paircache->addOverlappingPair(pa, pb);
        ++pbp->m_newpairs;
      }
    }
    void Process(const btDbvtNode *n) { Process(n, proxy->leaf); }
  };

  static void list_append(btDbvtProxy *item, btDbvtProxy *&list) {
    item->links[0] = 0;
    item->links[1] = list;
    if (list) list->links[0] = item;
    list = item;
  }
  static void list_remove(btDbvtProxy *item, btDbvtProxy *&list) {
    if (item->links[0]) item->links[0]->links[1] = item->links[1];
    else list = item->links[1];
    if (item->links[1]) item->links[1]->links[0] = item->links[0];
  }

  // btDbvt.cpp's createnode (the two-volume form) and deletenode, on the pool
  btDbvtNode *node_new(btDbvtNode *parent, void *data) {
    DR_ASSERT(n_free_nodes_ > 0);
    btDbvtNode *node = free_nodes_[--n_free_nodes_];
    node->parent = parent;
    node->data = data;
    node->childs[1] = 0;
    return node;
  }
  void node_delete(btDbvtNode *node) {
    DR_ASSERT(node >= nodes_ && node < nodes_ + kNodes && n_free_nodes_ < kNodes);
    free_nodes_[n_free_nodes_++] = node;
  }
  static int index_of(const btDbvtNode *node) { return node->parent->childs[1] == node; }

  // btDbvt::insert with btDbvt.cpp's insertleaf
  btDbvtNode *tree_insert(btDbvt &t, const btDbvtVolume &volume, void *data) {
    btDbvtNode *leaf = node_new(0, data);
    leaf->volume = volume;
    btDbvtNode *root = t.m_root;
    if (!t.m_root) {
      t.m_root = leaf;
      leaf->parent = 0;
    } else {
      if (!root->isleaf()) {
        do {
          root = root->childs[Select(leaf->volume, root->childs[0]->volume, root->childs[1]->volume)];
        } while (!root->isleaf());
      }
      btDbvtNode *prev = root->parent;
      btDbvtNode *node = node_new(prev, 0);
      Merge(leaf->volume, root->volume, node->volume);
      if (prev) {
        prev->childs[index_of(root)] = node;
        node->childs[0] = root;
        root->parent = node;
        node->childs[1] = leaf;
        leaf->parent = node;
        do {
          if (!prev->volume.Contain(node->volume)) Merge(prev->childs[0]->volume, prev->childs[1]->volume, prev->volume);
          else break;
          node = prev;
        } while (0 != (prev = node->parent));
      } else {
        node->childs[0] = root;
        root->parent = node;
        node->childs[1] = leaf;
        leaf->parent = node;
        t.m_root = node;
      }
    }
    ++t.m_leaves;
    return leaf;
  }

  // btDbvt::remove with btDbvt.cpp's removeleaf (whose return value remove does not use)
  void tree_remove(btDbvt &t, btDbvtNode *leaf) {
    if (leaf == t.m_root) {
      t.m_root = 0;
    } else {
      btDbvtNode *parent = leaf->parent;
      btDbvtNode *prev = parent->parent;
      btDbvtNode *sibling = parent->childs[1 - index_of(leaf)];
      if (prev) {
        prev->childs[index_of(parent)] = sibling;
        sibling->parent = prev;
        node_delete(parent);
        while (prev) {
          const btDbvtVolume pb = prev->volume;
          Merge(prev->childs[0]->volume, prev->childs[1]->volume, prev->volume);
          if (NotEqual(pb, prev->volume)) prev = prev->parent;
          else break;
        }
      } else {
        t.m_root = sibling;
        sibling->parent = 0;
        node_delete(parent);
      }
    }
    node_delete(leaf);
    --t.m_leaves;
  }

  // btDbvtBroadphase::collide (no profiling, DBVT_BP_ACCURATESLEEPING off as in Bullet's build)
  void collide_pooled(btDispatcher *dispatcher) {
    m_sets[0].optimizeIncremental(1 + (m_sets[0].m_leaves * m_dupdates) / 100);
    if (m_fixedleft) {
      const int count = 1 + (m_sets[1].m_leaves * m_fupdates) / 100;
      m_sets[1].optimizeIncremental(1 + (m_sets[1].m_leaves * m_fupdates) / 100);
      m_fixedleft = btMax<int>(0, m_fixedleft - count);
    }
    // dynamic -> fixed set
    m_stageCurrent = (m_stageCurrent + 1) % STAGECOUNT;
    btDbvtProxy *current = m_stageRoots[m_stageCurrent];
    if (current) {
      do {
        btDbvtProxy *next = current->links[1];
        list_remove(current, m_stageRoots[current->stage]);
        list_append(current, m_stageRoots[STAGECOUNT]);
        tree_remove(m_sets[0], current->leaf);
        ATTRIBUTE_ALIGNED16(btDbvtVolume) curAabb = btDbvtVolume::FromMM(current->m_aabbMin, current->m_aabbMax);
        current->leaf = tree_insert(m_sets[1], curAabb, current);
        current->stage = STAGECOUNT;
        current = next;
      } while (current);
      m_fixedleft = m_sets[1].m_leaves;
      m_needcleanup = true;
    }
    // collide dynamics
    {
      TreeCollider collider(this);
      if (m_deferedcollide) m_sets[0].collideTTpersistentStack(m_sets[0].m_root, m_sets[1].m_root, collider);
      if (m_deferedcollide) m_sets[0].collideTTpersistentStack(m_sets[0].m_root, m_sets[0].m_root, collider);
    }
    // clean up
    if (m_needcleanup) {
      btBroadphasePairArray &pairs = m_paircache->getOverlappingPairArray();
      if (pairs.size() > 0) {
        int ni = btMin(pairs.size(), btMax<int>(m_newpairs, (pairs.size() * m_cupdates) / 100));
        for (int i = 0; i < ni; ++i) {
          btBroadphasePair &p = pairs[(m_cid + i) % pairs.size()];
          btDbvtProxy *pa = static_cast<btDbvtProxy *>(p.m_pProxy0);
          btDbvtProxy *pb = static_cast<btDbvtProxy *>(p.m_pProxy1);
          if (!Intersect(pa->leaf->volume, pb->leaf->volume)) {
            m_paircache->removeOverlappingPair(pa, pb, dispatcher);
            --ni;
            --i;
          }
        }
        if (pairs.size() > 0) m_cid = (m_cid + ni) % pairs.size();
        else m_cid = 0;
      }
    }
    ++m_pid;
    m_newpairs = 1;
    m_needcleanup = false;
    if (m_updates_call > 0) m_updates_ratio = m_updates_done / (btScalar)m_updates_call;
    else m_updates_ratio = 0;
    m_updates_done /= 2;
    m_updates_call /= 2;
  }
};

#endif
