// The processes of a data-parallel training run (docs/training.md, "Several processes"): one alone
// (SingleProcess), or the ranks of an MPI job (app/processes.cpp). The trainers only exchange
// equal-sized byte records, so that what each rank sums next follows an order fixed by the data,
// whatever the number of ranks.
#pragma once
#include <cstddef>
#include <string>

namespace gd {

class Collective {
 public:
  virtual ~Collective() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  // Every rank sends `bytes` bytes; every rank receives all of them, rank 0's first (size() * bytes).
  virtual void allgather(const void* send, std::size_t bytes, void* recv) = 0;
  // Sends `bytes` to `partner` and receives as many from it; every rank calls it at once.
  virtual void sendrecv(int partner, const void* send, std::size_t bytes, void* recv) = 0;
  // Ends every rank of the run at once with `code`; the caller has said why.
  [[noreturn]] virtual void abort(int code) = 0;
  // "rank 1 of 4: " in a run of several processes, "" alone: the prefix of a rank's own messages.
  std::string prefix() const;
};

class SingleProcess final : public Collective {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  void allgather(const void* send, std::size_t bytes, void* recv) override;
  void sendrecv(int partner, const void* send, std::size_t bytes, void* recv) override;
  [[noreturn]] void abort(int code) override;
};

// The process alone: what the trainers use when given no collective.
Collective& single_process();

}  // namespace gd
