// The blind history of each robot: rings of raw observations and the normalised rows a network reads.
#include "control/frame_history.hpp"

#include <cstring>
#include <string>

#include "core/error.hpp"
#include "nn/serial.hpp"
#include "task/observation.hpp"

namespace wh::control {

namespace {
constexpr int kMaxFrames = 200;
constexpr int kMaxStride = 500;
}  // namespace

int FrameLayout::rows() const { return (frames + 1) * task::kObsSize; }

void FrameLayout::validate(const std::string& context) const {
  if (frames < 0 || frames > kMaxFrames)
    throw UsageError(context + ": expected 0 to " + std::to_string(kMaxFrames) + " history frames, got " + std::to_string(frames));
  if (stride < 1 || stride > kMaxStride)
    throw UsageError(context + ": expected a history stride of 1 to " + std::to_string(kMaxStride) + " control steps, got " +
                     std::to_string(stride));
}

io::Map FrameLayout::to_map() const {
  io::Map m;
  m.put("frames", frames).put("stride", stride);
  return m;
}

FrameLayout FrameLayout::from_fields(const io::Fields& f) {
  FrameLayout l;
  const int64_t frames = f.integer("frames");
  if (frames < 0 || frames > kMaxFrames) f.fail("frames", "an integer from 0 to " + std::to_string(kMaxFrames));
  l.frames = static_cast<int>(frames);
  l.stride = nn::read_size(f, "stride", kMaxStride);
  return l;
}

FrameHistory::FrameHistory(const FrameLayout& layout, int robots)
    : layout_(layout), robots_(robots), steps_(layout.history_steps()) {
  rows_.assign(static_cast<size_t>(robots) * static_cast<size_t>(steps_) * task::kObsSize, 0.f);
  head_.assign(static_cast<size_t>(robots), 0);
}

void FrameHistory::start(int robot, const float* obs) {
  float* ring = rows_.data() + static_cast<size_t>(robot) * static_cast<size_t>(steps_) * task::kObsSize;
  for (int k = 0; k < steps_; ++k) std::memcpy(ring + static_cast<size_t>(k) * task::kObsSize, obs, sizeof(float) * task::kObsSize);
  head_[static_cast<size_t>(robot)] = 0;
}

void FrameHistory::push(int robot, const float* obs) {
  int& head = head_[static_cast<size_t>(robot)];
  head = (head + 1) % steps_;
  float* ring = rows_.data() + static_cast<size_t>(robot) * static_cast<size_t>(steps_) * task::kObsSize;
  std::memcpy(ring + static_cast<size_t>(head) * task::kObsSize, obs, sizeof(float) * task::kObsSize);
}

void FrameHistory::features(int robot, const nn::RunningNormalizer* normalizer, float* out) const {
  const float* ring = rows_.data() + static_cast<size_t>(robot) * static_cast<size_t>(steps_) * task::kObsSize;
  const int head = head_[static_cast<size_t>(robot)];
  for (int f = 0; f <= layout_.frames; ++f) {
    const int slot = ((head - f * layout_.stride) % steps_ + steps_) % steps_;
    const float* src = ring + static_cast<size_t>(slot) * task::kObsSize;
    float* dst = out + static_cast<size_t>(f) * task::kObsSize;
    if (normalizer) {
      nn::MatrixMap o(dst, task::kObsSize, 1);
      normalizer->normalize(nn::ConstMatrixMap(src, task::kObsSize, 1), o);
    } else {
      std::memcpy(dst, src, sizeof(float) * task::kObsSize);
    }
  }
}

io::Map FrameHistory::save_state() const {
  io::Map m;
  m.put("robots", robots_).put("steps", steps_).put("head", head_).put("rows", rows_);
  return m;
}

void FrameHistory::load_state(const io::Fields& f) {
  if (f.integer("robots") != robots_ || f.integer("steps") != steps_)
    f.fail("robots", std::to_string(robots_) + " robots of " + std::to_string(steps_) + " history steps");
  std::vector<double> head = f.numbers("head", static_cast<size_t>(robots_));
  for (int i = 0; i < robots_; ++i) {
    if (head[static_cast<size_t>(i)] < 0 || head[static_cast<size_t>(i)] >= steps_) f.fail("head", "slots inside the history");
    head_[static_cast<size_t>(i)] = static_cast<int>(head[static_cast<size_t>(i)]);
  }
  rows_ = f.floats("rows", rows_.size());
}

}  // namespace wh::control
