// advise_huge_pages: transparent huge pages for the mesh-sized arrays a bind allocates.
#include <cstdint>

#include <pointanim/mesh.hpp>

#include "memory.hpp"

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace pa::mesh {

void advise_huge_pages(const void* data, size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  // Below two huge pages the rounding would cost more memory than the faults it saves.
  constexpr size_t smallest = size_t{4} << 20;
  constexpr uintptr_t page = 4096;
  if (data == nullptr || bytes < smallest)
    return;
  const auto first = reinterpret_cast<uintptr_t>(data);
  const uintptr_t begin = (first + page - 1) & ~(page - 1);
  const uintptr_t end = (first + bytes) & ~(page - 1);
  // Only the allocation's own whole pages; a refusal (THP disabled, an old kernel) is harmless.
  static_cast<void>(madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE));
#else
  static_cast<void>(data);
  static_cast<void>(bytes);
#endif
}

}  // namespace pa::mesh
