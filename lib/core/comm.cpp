// One process's communicator: every collective a copy of its own values (ppo-train without MPI).
#include "core/comm.hpp"

namespace wh {

bool Comm::any(bool flag) {
  if (size() == 1) return flag;
  std::vector<unsigned char> all(static_cast<size_t>(size()));
  unsigned char mine = flag ? 1 : 0;
  all_gather(&mine, 1, all.data());
  for (unsigned char f : all)
    if (f) return true;
  return false;
}

namespace {
template <typename T>
void reduce_in_rank_order(Comm& c, T* data, size_t n, std::vector<T>& scratch, bool mean) {
  if (c.size() == 1) return;
  const auto ranks = static_cast<size_t>(c.size());
  scratch.resize(ranks * n);
  c.all_gather(data, n, scratch.data());
  for (size_t i = 0; i < n; ++i) {
    double s = 0;
    for (size_t r = 0; r < ranks; ++r) s += static_cast<double>(scratch[r * n + i]);
    data[i] = static_cast<T>(mean ? s / static_cast<double>(ranks) : s);
  }
}
}  // namespace

void Comm::mean_in_rank_order(float* data, size_t n, std::vector<float>& scratch) {
  reduce_in_rank_order(*this, data, n, scratch, true);
}
void Comm::mean_in_rank_order(double* data, size_t n, std::vector<double>& scratch) {
  reduce_in_rank_order(*this, data, n, scratch, true);
}
void Comm::sum_in_rank_order(double* data, size_t n, std::vector<double>& scratch) {
  reduce_in_rank_order(*this, data, n, scratch, false);
}

}  // namespace wh
