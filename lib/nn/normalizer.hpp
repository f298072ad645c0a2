// Running observation normalisation: per-feature mean and variance over every sample seen (Chan et al.'s parallel
// merge of batch statistics, in double), applied as clip((x - mean) / (std + eps), -clip, clip) in float32.
#pragma once
#include <cstdint>

#include "io/record.hpp"
#include "nn/mlp.hpp"

namespace wh::nn {

struct NormalizerConfig {
  double eps = 1e-2;   // added to the standard deviation (rsl_rl's empirical normaliser uses 1e-2)
  double clip = 5.0;   // bound on the normalised value
};

class RunningNormalizer {
 public:
  RunningNormalizer() = default;
  explicit RunningNormalizer(int dim, NormalizerConfig config = {});

  int dim() const { return static_cast<int>(mean_.size()); }
  double count() const { return count_; }
  const Eigen::VectorXd& mean() const { return mean_; }
  // Population variance (sum of squared deviations / count); zero before any sample.
  Eigen::VectorXd variance() const;
  const NormalizerConfig& config() const { return config_; }

  // Folds in a batch (dim x B), one sample per column; allocation-free.
  void update(const ConstMatrixRef& batch);
  // Folds in statistics gathered elsewhere (another thread's or process's), as if their samples came next.
  void merge(const RunningNormalizer& other);
  // Forgets every sample (count 0), keeping the dimension.
  void clear();
  // The statistics as 1 + 2 dim doubles (count, mean, m2), to send to another process; merge_packed folds them in.
  size_t packed_size() const { return 1 + 2 * static_cast<size_t>(dim()); }
  void pack(double* out) const;
  void merge_packed(const double* in);
  // out = clip((x - mean) / (std + eps)); out may be x itself. Allocation-free.
  void normalize(const ConstMatrixRef& x, Eigen::Ref<Matrix> out) const;
  // What normalize applies, in float32: clip((x - shift) * scale, -clip, clip) (the exporters write these).
  const Vector& shift() const { return shift_; }
  const Vector& scale() const { return scale_; }

  // dim, count, mean and m2 (sums of squared deviations: variance = m2 / count), float64 so a resume is exact;
  // eps, clip.
  io::Map to_map() const;
  // Reads to_map's fields. `applied`: the reader normalises with it, so it must have seen samples (count > 0;
  // with none every value would be divided by eps alone); a normaliser kept only to go on gathering may be empty.
  static RunningNormalizer from_fields(const io::Fields& f, bool applied = false);

 private:
  void refresh();  // recomputes the float32 shift and scale used by normalize

  NormalizerConfig config_;
  double count_ = 0;
  Eigen::VectorXd mean_, m2_;
  Eigen::VectorXd batch_mean_, batch_m2_;
  Vector shift_, scale_;
};

}  // namespace wh::nn
