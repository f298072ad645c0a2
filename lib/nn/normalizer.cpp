// The normaliser: batch moments by a two-pass sum in column order, merged into the running moments.
#include "nn/normalizer.hpp"

#include <cmath>
#include <string>

#include "core/error.hpp"
#include "nn/serial.hpp"

namespace wh::nn {

RunningNormalizer::RunningNormalizer(int dim, NormalizerConfig config) : config_(config) {
  if (dim < 1 || dim > 65536) throw UsageError("normalizer: dimension " + std::to_string(dim) + " out of range (expected 1 to 65536)");
  if (!(config.eps > 0) || !std::isfinite(config.eps)) throw UsageError("normalizer: eps must be positive");
  if (!(config.clip > 0)) throw UsageError("normalizer: clip must be positive");
  mean_ = Eigen::VectorXd::Zero(dim);
  m2_ = Eigen::VectorXd::Zero(dim);
  batch_mean_ = Eigen::VectorXd::Zero(dim);
  batch_m2_ = Eigen::VectorXd::Zero(dim);
  shift_ = Vector::Zero(dim);
  scale_ = Vector::Zero(dim);
  refresh();
}

Eigen::VectorXd RunningNormalizer::variance() const {
  if (count_ <= 0) return Eigen::VectorXd::Zero(mean_.size());
  return m2_ / count_;
}

void RunningNormalizer::update(const ConstMatrixRef& batch) {
  if (batch.rows() != mean_.size())
    throw Error("normalizer update: expected " + std::to_string(mean_.size()) + " rows, got " + std::to_string(batch.rows()));
  const Eigen::Index n = batch.cols();
  if (n == 0) return;
  batch_mean_.setZero();
  for (Eigen::Index j = 0; j < n; ++j) batch_mean_ += batch.col(j).cast<double>();
  batch_mean_ /= static_cast<double>(n);
  batch_m2_.setZero();
  for (Eigen::Index j = 0; j < n; ++j) batch_m2_ += (batch.col(j).cast<double>() - batch_mean_).array().square().matrix();
  const double nb = static_cast<double>(n);
  const double total = count_ + nb;
  for (Eigen::Index i = 0; i < mean_.size(); ++i) {
    const double delta = batch_mean_[i] - mean_[i];
    mean_[i] += delta * nb / total;
    m2_[i] += batch_m2_[i] + delta * delta * count_ * nb / total;
  }
  count_ = total;
  refresh();
}

void RunningNormalizer::clear() {
  count_ = 0;
  mean_.setZero();
  m2_.setZero();
  refresh();
}

void RunningNormalizer::pack(double* out) const {
  out[0] = count_;
  for (Eigen::Index i = 0; i < mean_.size(); ++i) {
    out[1 + i] = mean_[i];
    out[1 + mean_.size() + i] = m2_[i];
  }
}

void RunningNormalizer::merge_packed(const double* in) {
  const double other_count = in[0];
  if (other_count <= 0) return;
  const double total = count_ + other_count;
  for (Eigen::Index i = 0; i < mean_.size(); ++i) {
    const double delta = in[1 + i] - mean_[i];
    mean_[i] += delta * other_count / total;
    m2_[i] += in[1 + mean_.size() + i] + delta * delta * count_ * other_count / total;
  }
  count_ = total;
  refresh();
}

void RunningNormalizer::merge(const RunningNormalizer& other) {
  if (other.dim() != dim()) throw Error("normalizer merge: dimensions differ");
  if (other.count_ <= 0) return;
  const double total = count_ + other.count_;
  for (Eigen::Index i = 0; i < mean_.size(); ++i) {
    const double delta = other.mean_[i] - mean_[i];
    mean_[i] += delta * other.count_ / total;
    m2_[i] += other.m2_[i] + delta * delta * count_ * other.count_ / total;
  }
  count_ = total;
  refresh();
}

void RunningNormalizer::refresh() {
  for (Eigen::Index i = 0; i < mean_.size(); ++i) {
    const double var = count_ > 0 ? m2_[i] / count_ : 0.0;
    shift_[i] = static_cast<float>(mean_[i]);
    scale_[i] = static_cast<float>(1.0 / (std::sqrt(var) + config_.eps));
  }
}

void RunningNormalizer::normalize(const ConstMatrixRef& x, Eigen::Ref<Matrix> out) const {
  if (x.rows() != mean_.size() || out.rows() != x.rows() || out.cols() != x.cols())
    throw Error("normalizer: expected " + std::to_string(mean_.size()) + " rows and matching shapes");
  const float c = static_cast<float>(config_.clip);
  for (Eigen::Index j = 0; j < x.cols(); ++j)
    out.col(j) = ((x.col(j) - shift_).cwiseProduct(scale_)).cwiseMax(-c).cwiseMin(c);
}

io::Map RunningNormalizer::to_map() const {
  io::Map r;
  r.put("dim", dim());
  r.put("count", count_);
  r.put("mean", std::vector<double>(mean_.data(), mean_.data() + mean_.size()));
  r.put("m2", std::vector<double>(m2_.data(), m2_.data() + m2_.size()));
  r.put("eps", config_.eps);
  r.put("clip", config_.clip);
  return r;
}

RunningNormalizer RunningNormalizer::from_fields(const io::Fields& f, bool applied) {
  const int dim = read_size(f, "dim", 65536);
  NormalizerConfig c;
  c.eps = f.number("eps");
  if (!(c.eps > 0)) f.fail("eps", "a positive number");
  c.clip = f.number("clip");
  if (!(c.clip > 0)) f.fail("clip", "a positive number");
  const double count = f.number("count");
  if (count < 0) f.fail("count", "a non-negative number");
  if (applied && !(count > 0))
    f.fail("count", "a positive number of samples (with none, every observation would be divided by eps alone)");
  const std::vector<double> mean = f.numbers("mean", static_cast<size_t>(dim));
  const std::vector<double> m2 = f.numbers("m2", static_cast<size_t>(dim));
  RunningNormalizer n(dim, c);
  n.count_ = count;
  for (int i = 0; i < dim; ++i) {
    if (m2[static_cast<size_t>(i)] < 0) f.fail("m2", "non-negative sums of squared deviations");
    n.mean_[i] = mean[static_cast<size_t>(i)];
    n.m2_[i] = m2[static_cast<size_t>(i)];
  }
  n.refresh();
  return n;
}

}  // namespace wh::nn
