// The heap of hanim-view, set up for big worlds before anything is allocated.
//
// A big world touches hundreds of MB for the first time while it is parsed, flattened, uploaded
// and drawn (llvmpipe bins every triangle of the first frame into fresh memory). On the virtual
// machines this runs on, each 4 KiB page fault is expensive: the faults were most of the big
// world's first frame (docs/PERFORMANCE.md). Transparent huge pages cut their number 512-fold,
// but Debian's default THP mode only gives them to memory advised with MADV_HUGEPAGE, which
// malloc's memory never is (the glibc.malloc.hugetlb tunable would do it, but tunables are read
// before main). So: one arena for every thread, everything from the sbrk heap and nothing given
// back, and address space reserved at the heap's top and advised for huge pages before the
// world is read. Reserved pages cost nothing until they are touched.
#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>

#include "view.hpp"

namespace hanim::view {

bool prepare_heap(std::size_t reserve_bytes) {
  if (const char* e = std::getenv("HANIM_VIEW_HUGE_HEAP"); e && e[0] == '0') return false;
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  return false;  // a sanitizer's allocator is not glibc's: the options below mean nothing there
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
  return false;
#endif
#endif
  constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
  // Every allocation from the one sbrk heap (threads included), and none returned, so what the
  // reserve advised is what malloc hands out.
  if (!mallopt(M_ARENA_MAX, 1) || !mallopt(M_MMAP_MAX, 0)) return false;
  if (!mallopt(M_TRIM_THRESHOLD,
               static_cast<int>(std::min<std::size_t>(reserve_bytes + 2 * kHuge, INT32_MAX))))
    return false;
  void* block = std::malloc(reserve_bytes);
  if (!block) return false;
  const auto begin = (reinterpret_cast<std::uintptr_t>(block) + kHuge - 1) & ~(kHuge - 1);
  const auto end = (reinterpret_cast<std::uintptr_t>(block) + reserve_bytes) & ~(kHuge - 1);
  const bool advised =
      end > begin && madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE) == 0;
  std::free(block);  // back to malloc's free top chunk, not to the system (trim threshold)
  return advised;
}

}  // namespace hanim::view
