#pragma once
// A bounded history of block sums of one integer series, for the likelihood refinement of the
// slow noise terms (block_likelihood.hpp). At most kBlockCapacity blocks are kept; when the
// store is full, neighbouring blocks are merged and the block length doubles, so the memory is
// fixed whatever the duration and the history always spans the whole series. Sums are exact
// int64 (raw LSB).
#include <array>
#include <cstddef>
#include <cstdint>

namespace vimu::host::allan {

inline constexpr std::size_t kBlockCapacity = 4096;  // even; 32 KiB per series

class BlockMeans {
 public:
  void push(std::int64_t value) {
    partial_sum_ += value;
    if (++partial_count_ == block_length_) close_block();
  }
  void push(const std::int64_t* values, std::size_t count) {
    for (std::size_t i = 0; i < count; ++i) push(values[i]);
  }

  std::size_t blocks() const { return count_; }                 // complete blocks
  std::uint64_t block_length() const { return block_length_; }  // samples per block
  std::int64_t block_sum(std::size_t index) const { return sums_[index]; }

 private:
  void close_block();

  std::array<std::int64_t, kBlockCapacity> sums_{};
  std::size_t count_ = 0;
  std::uint64_t block_length_ = 1;
  std::int64_t partial_sum_ = 0;
  std::uint64_t partial_count_ = 0;
};

}  // namespace vimu::host::allan
