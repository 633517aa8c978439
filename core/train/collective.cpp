#include "core/train/collective.hpp"

#include <cstdlib>
#include <cstring>

namespace gd {

std::string Collective::prefix() const {
  return size() > 1 ? "rank " + std::to_string(rank()) + " of " + std::to_string(size()) + ": " : "";
}

void SingleProcess::allgather(const void* send, std::size_t bytes, void* recv) {
  if (bytes > 0 && send != recv) std::memmove(recv, send, bytes);
}

void SingleProcess::sendrecv(int, const void* send, std::size_t bytes, void* recv) { allgather(send, bytes, recv); }

void SingleProcess::abort(int code) { std::_Exit(code); }

Collective& single_process() {
  static SingleProcess alone;
  return alone;
}

}  // namespace gd
