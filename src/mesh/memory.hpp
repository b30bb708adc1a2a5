// Private to the bind-time code (src/mesh, src/tangent_space): storage for mesh-sized arrays.
#pragma once

#include <cstddef>
#include <vector>

namespace pa::mesh {

// Asks the kernel to back the whole pages of [data, data + bytes) with transparent huge pages
// (Linux with THP in "madvise" or "always" mode; nothing elsewhere, nor below 4 MiB). Call it
// before the memory is first written: a fresh array then takes one page fault per 2 MiB instead
// of one per 4 KiB, and those faults were a third of a 1M-vertex bind's time on virtual machines
// (docs/performance.md). Advice only: no content or result changes.
void advise_huge_pages(const void* data, size_t bytes);

// values.resize(size), advising fresh storage (advise_huge_pages) before resize first writes it.
template <class T>
void resize_advised(std::vector<T>& values, size_t size) {
  if (values.capacity() < size) {
    std::vector<T> fresh;
    fresh.reserve(size);
    advise_huge_pages(fresh.data(), size * sizeof(T));
    fresh.assign(values.begin(), values.end());
    values.swap(fresh);
  }
  values.resize(size);
}

}  // namespace pa::mesh
