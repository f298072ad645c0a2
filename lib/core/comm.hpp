// The processes one training run is spread over (data-parallel PPO: each simulates its share of the robots and
// the gradients are averaged). This base class is one process on its own, where every collective is a copy; the
// MPI implementation (lib/mpi) is linked only into ppo-train. Collectives gather every rank's values in rank order
// and each rank reduces them itself in that order, so every rank holds bit-identical results (an MPI all-reduce
// may sum in a different order on different ranks).
#pragma once
#include <cstddef>
#include <cstring>
#include <string>
#include <vector>

namespace wh {

class Comm {
 public:
  virtual ~Comm() = default;
  virtual int rank() const { return 0; }
  virtual int size() const { return 1; }
  // Every rank's `bytes` bytes, rank after rank, into out (size() x bytes), the same on every rank.
  virtual void all_gather_raw(const void* in, size_t bytes, void* out) { std::memcpy(out, in, bytes); }
  // Every rank's string (any length), in rank order, the same on every rank.
  virtual std::vector<std::string> all_gather_bytes(const std::string& mine) { return {mine}; }
  // Ends every process of the run with this exit status (after one of them failed); nothing for one process.
  virtual void abort(int /*code*/) {}
  // Wall time spent in collectives so far, s (0 for one process).
  virtual double seconds() const { return 0; }

  // Typed all-gather: out holds size() x n values.
  template <typename T>
  void all_gather(const T* in, size_t n, T* out) { all_gather_raw(in, n * sizeof(T), out); }
  // True on every rank when `flag` is true on any rank.
  bool any(bool flag);
  // data[i] = the mean over ranks of data[i], summed in rank order in double; scratch is reused between calls.
  void mean_in_rank_order(float* data, size_t n, std::vector<float>& scratch);
  void mean_in_rank_order(double* data, size_t n, std::vector<double>& scratch);
  // data[i] = the sum over ranks of data[i], in rank order.
  void sum_in_rank_order(double* data, size_t n, std::vector<double>& scratch);
};

}  // namespace wh
