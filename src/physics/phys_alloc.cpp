// phys_alloc.cpp: Bullet's memory from a per-thread arena, through Bullet's own allocator hook
// (btAlignedAllocSetCustomAligned, LinearMath/btAlignedAllocator.h), so that no step allocates.
//
// Bullet allocates inside a step: a body that joins the world (the ground near touchdown, the
// locked body at each lock, the bodies back at each unlock) gets a broadphase proxy and tree
// nodes, a new ground pair's compound algorithm its child array, and a world's arrays (islands,
// pairs, solver rows) double in its first steps. Every such allocation goes through
// btAlignedAlloc, and the hook sends it here: blocks of power-of-two classes carved from chunks
// reserved when a world is made (dr_phys_alloc_reserve, outside any step) and recycled through
// one free list per class. A block that cannot come from the arena (no arena on this thread,
// an alignment over 16, a chunk used up) comes from malloc, which test_noalloc sees.
//
// Why the arena pointer is thread-local: the hook is one pair of function pointers for the
// whole process, while each campaign thread steps its own world. A thread-local arena gives each
// thread its own blocks without a lock on the common path (the lock below is taken only by the
// owner in practice) and keeps where one thread's blocks lie independent of the others', so
// threads never share memory through Bullet. Results do not depend on addresses (the pair cache
// orders by proxy id, the solver by its row lists), checked by test_campaign's 1- against
// 2-thread identity and the golden table.
//
// Bullet's default allocator returns zeroed memory (measured on this build: a block written and
// freed comes back all zero), and Bullet 3.24's code may rely on it, so every block handed out
// here is zeroed too. Every block carries a 16-byte header (owner arena or none, class or
// offset, a check word), so a free needs no search. The hook is installed once, before
// droprig's first Bullet object (dr_phys_create, dr_phys_bench_bare): a block Bullet allocated
// before it would not carry the header (DR_ASSERT catches it).
#include "phys_internal.h"

#include <LinearMath/btAlignedAllocator.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <mutex>

#include "../dr_assert.h"

namespace {
constexpr size_t kHeader = 16;             // bytes before each payload; payloads 16-aligned
constexpr int kMinClass = 5, kClasses = 40;  // blocks of 2^5 = 32 bytes and up
constexpr size_t kChunk = size_t(4) << 20;   // bytes: a new chunk
constexpr size_t kWorldReserve = size_t(2) << 20;  // bytes free in the chunk when a world is made
constexpr int kMaxChunks = 32;
constexpr uint32_t kCheck = 0xd7a11ce5u;

struct Arena;
struct Header {
  Arena *owner;    // nullptr: from malloc
  uint32_t word;   // the class (arena) or the payload's offset from malloc's pointer (heap)
  uint32_t check;  // kCheck
};
static_assert(sizeof(Header) == kHeader, "header size");

struct FreeBlock {
  FreeBlock *next;
};

struct Arena {
  std::mutex mu;  // frees may come from another thread (a world freed where it was not made)
  char *chunks[kMaxChunks] = {};
  int n_chunks = 0;
  char *bump = nullptr, *bump_end = nullptr;
  FreeBlock *free_list[kClasses] = {};
  long heap_blocks = 0;  // blocks of this thread that had to come from malloc
  size_t reserved = 0;   // bytes in chunks
  size_t in_use = 0;     // bytes in live blocks (classes)
};

std::mutex g_mu;                 // the orphan list and the hook's installation
Arena *g_orphans[256];           // arenas of threads that have ended, for new threads
int g_n_orphans = 0;
long g_heap_blocks = 0;          // blocks from malloc on threads with no arena (atomic below)

struct ThreadArena {
  Arena *a = nullptr;
  ~ThreadArena() {  // the thread ends: its arena (and any live blocks) goes to the next thread
    if (!a) return;
    std::lock_guard<std::mutex> g(g_mu);
    if (g_n_orphans < int(sizeof g_orphans / sizeof g_orphans[0])) g_orphans[g_n_orphans++] = a;
    a = nullptr;
  }
};
thread_local ThreadArena t_arena;

int class_of(size_t total) {
  int c = kMinClass;
  while ((size_t(1) << c) < total) c++;
  return c;
}

void *heap_block(size_t size, int alignment, Arena *a) {
  size_t align = alignment > 16 ? size_t(alignment) : 16;
  char *base = static_cast<char *>(malloc(size + align + kHeader));
  if (!base) return nullptr;
  uintptr_t p = (reinterpret_cast<uintptr_t>(base) + kHeader + align - 1) & ~uintptr_t(align - 1);
  char *payload = reinterpret_cast<char *>(p);
  Header *h = reinterpret_cast<Header *>(payload - kHeader);
  h->owner = nullptr;
  h->word = uint32_t(payload - base);
  h->check = kCheck;
  memset(payload, 0, size);
  if (a) {
    std::lock_guard<std::mutex> g(a->mu);
    a->heap_blocks++;
  } else {
    __atomic_fetch_add(&g_heap_blocks, 1, __ATOMIC_RELAXED);
  }
  return payload;
}

void *arena_alloc(size_t size, int alignment) {
  Arena *a = t_arena.a;
  if (!a) return heap_block(size, alignment, nullptr);
  int c = class_of(size + kHeader);
  if (alignment > 16 || c >= kClasses) return heap_block(size, alignment, a);
  size_t block = size_t(1) << c;
  char *b;
  {
    std::lock_guard<std::mutex> g(a->mu);
    if (a->free_list[c]) {
      b = reinterpret_cast<char *>(a->free_list[c]);
      a->free_list[c] = a->free_list[c]->next;
    } else if (size_t(a->bump_end - a->bump) >= block) {
      b = a->bump;
      a->bump += block;
    } else {
      b = nullptr;
    }
    if (b) a->in_use += block;
  }
  if (!b) return heap_block(size, alignment, a);
  Header *h = reinterpret_cast<Header *>(b);
  h->owner = a;
  h->word = uint32_t(c);
  h->check = kCheck;
  memset(b + kHeader, 0, size);
  return b + kHeader;
}

void arena_free(void *p) {
  if (!p) return;
  char *payload = static_cast<char *>(p);
  Header *h = reinterpret_cast<Header *>(payload - kHeader);
  DR_ASSERT(h->check == kCheck);  // a block from before the hook, or not Bullet's
  Arena *a = h->owner;
  if (!a) {
    free(payload - h->word);
    return;
  }
  int c = int(h->word);
  h->check = 0;
  std::lock_guard<std::mutex> g(a->mu);
  FreeBlock *f = reinterpret_cast<FreeBlock *>(h);
  f->next = a->free_list[c];
  a->free_list[c] = f;
  a->in_use -= size_t(1) << c;
}

void install_hook() {
  static std::once_flag once;
  std::call_once(once, [] { btAlignedAllocSetCustomAligned(arena_alloc, arena_free); });
}
}  // namespace

void dr_phys_alloc_hook() { install_hook(); }

void dr_phys_alloc_reserve() {
  install_hook();
  if (!t_arena.a) {
    std::lock_guard<std::mutex> g(g_mu);
    t_arena.a = g_n_orphans ? g_orphans[--g_n_orphans] : new Arena();
  }
  Arena *a = t_arena.a;
  std::lock_guard<std::mutex> g(a->mu);
  if (size_t(a->bump_end - a->bump) >= kWorldReserve || a->n_chunks == kMaxChunks) return;
  char *chunk = static_cast<char *>(malloc(kChunk));
  if (!chunk) return;
  // 16-aligned (malloc's) and kept for the process: blocks of it may outlive the world
  a->chunks[a->n_chunks++] = chunk;
  a->bump = chunk;
  a->bump_end = chunk + kChunk;
  a->reserved += kChunk;
}

extern "C" void dr_phys_alloc_stats(dr_phys_alloc_info *info) {
  memset(info, 0, sizeof *info);
  info->heap_blocks_unowned = __atomic_load_n(&g_heap_blocks, __ATOMIC_RELAXED);
  Arena *a = t_arena.a;
  if (!a) return;
  std::lock_guard<std::mutex> g(a->mu);
  info->reserved = double(a->reserved);
  info->in_use = double(a->in_use);
  info->heap_blocks = a->heap_blocks;
}
