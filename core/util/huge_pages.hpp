// Large buffers on transparent huge pages: a buffer's first touch then faults once per 2 MB instead
// of once per 4 KB. A page fault is expensive in a virtual machine, and the big buffers of training
// (the prepared frames, a batch's activations and gradients) are touched for the first time in
// full. Advice only: where the kernel offers no huge pages (THP "never"), nothing changes.
#pragma once
#include <cstddef>
#include <vector>

namespace gd {

constexpr std::size_t huge_page_bytes = std::size_t{2} << 20;

// Advises the whole 2 MB pages inside [p, p + bytes), before they are first written.
void advise_huge_pages(void* p, std::size_t bytes);

// v = n zeros, its storage reserved and advised before the zeros touch it.
template <class T>
void assign_zeros_on_huge_pages(std::vector<T>& v, std::size_t n) {
  v.clear();
  v.reserve(n);
  advise_huge_pages(v.data(), v.capacity() * sizeof(T));
  v.assign(n, T{});
}

}  // namespace gd
