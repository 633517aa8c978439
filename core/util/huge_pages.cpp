#include "core/util/huge_pages.hpp"

#include <sys/mman.h>

#include <cstdint>

namespace gd {

void advise_huge_pages(void* p, std::size_t bytes) {
  const auto begin = reinterpret_cast<std::uintptr_t>(p), end = begin + bytes;
  const std::uintptr_t first = (begin + huge_page_bytes - 1) / huge_page_bytes * huge_page_bytes,
                       last = end / huge_page_bytes * huge_page_bytes;
  if (last > first) ::madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
}

}  // namespace gd
