#include "vimu/host/allan/block_means.hpp"

namespace vimu::host::allan {

static_assert(kBlockCapacity % 2 == 0, "blocks merge in pairs");

void BlockMeans::close_block() {
  if (count_ == kBlockCapacity) {
    // Merge pairs; the block just completed becomes the first half of a longer one.
    for (std::size_t i = 0; i < kBlockCapacity / 2; ++i) sums_[i] = sums_[2 * i] + sums_[2 * i + 1];
    count_ = kBlockCapacity / 2;
    block_length_ *= 2;
    return;  // partial_sum_ / partial_count_ carry on towards the doubled length
  }
  sums_[count_++] = partial_sum_;
  partial_sum_ = 0;
  partial_count_ = 0;
}

}  // namespace vimu::host::allan
