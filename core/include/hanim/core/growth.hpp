// Growing a vector that is appended to for a long time (a live stream's frames) so that an
// append costs the same at any length.
#pragma once

#include <algorithm>
#include <cstddef>
#include <type_traits>
#include <vector>

namespace hanim::core {

// Makes room in `v` for `size` elements: when its capacity is short, it doubles (at least to
// `size`) and the whole new block is written once now, so that the appends that fill it later
// land on memory already mapped. Without this, every append into a block the allocator took
// fresh from the system (each block past glibc's mmap threshold is) page-faults its pages one by
// one: measured here, 2 faults and about 20 us of a live stream's frame at minute 30, none at
// minute 1 (docs/PERFORMANCE.md). The growing call pays for it, as it already pays for the copy.
// Doubling stops at `limit` elements (a bound the caller never grows past: all of it is mapped,
// so unused capacity is memory held). The size and contents are unchanged. Throws what the
// allocation throws (std::bad_alloc), with `v` as it was.
template <class T>
void reserve_touched(std::vector<T>& v, std::size_t size,
                     std::size_t limit = static_cast<std::size_t>(-1)) {
  static_assert(std::is_trivially_destructible_v<T>, "shrinking back must not run destructors");
  if (size <= v.capacity()) return;
  const std::size_t n = v.size();
  std::vector<T> grown;
  grown.reserve(std::max(size, std::min(2 * v.capacity(), limit)));
  grown.assign(v.begin(), v.end());
  grown.resize(grown.capacity());  // writes every element: maps every page
  grown.resize(n);                 // the capacity stays
  v.swap(grown);
}

}  // namespace hanim::core
