// Internal to the signal reductions: block sizes, the pairwise merger and the kernels'
// instruction-set variants (moments_kernel.cpp, compiled once per variant).
#pragma once

#include <cstdint>

#include "gearcore/moments.hpp"

namespace gearcore::signal {

// Samples per block: the block is re-read from L1 in the second pass, so the data crosses
// the memory bus once.
constexpr std::int64_t kBlock = 2048;
// Blocks per parallel chunk, a power of two (2^kChunkLevel) so that chunks are subtrees of
// the pairwise merge tree: results are bit-identical for every thread count.
constexpr int kChunkLevel = 5;
constexpr std::int64_t kChunkBlocks = std::int64_t{1} << kChunkLevel;
constexpr std::int64_t kChunk = kBlock * kChunkBlocks;

// The range of |x - mean| (and of the difference of two block means in a merge) that the
// unscaled path takes: 4th powers within 2^+-800, so sums over up to 2^63 samples and
// the merge's products of counts (n^2 m2, n delta^4) neither overflow nor underflow, and
// anything smaller than 2^-200 that does underflow is negligible beside the rest.
constexpr int kDevExponent = 200;
constexpr double kMaxDev = 0x1p200, kMinDev = 0x1p-200;
// |x| above 2^1000: a block sum of 2048 samples (2^11) could overflow.
constexpr double kMaxValue = 0x1p1000;

// Pairwise (binary-counter) merging of partial reductions in order: the rounding error
// grows with log(blocks), not with their number. Items pushed with equal `level` are
// equal-sized siblings; a ragged last item is pushed with level -1. Defined in
// moments.cpp, out of line, so both kernel variants share one baseline copy.
class PairwiseMerger {
public:
    void push(Moments m, int level);
    Moments finish();

private:
    Moments stack_[64];
    int levels_[64] = {};
    int size_ = 0;
};

#define GEARCORE_DECLARE_KERNELS(ns)                                                           \
    namespace ns {                                                                             \
    Moments reduce(const double* x, std::int64_t n, std::int64_t stride, bool omit_nan);       \
    Moments reduce(const float* x, std::int64_t n, std::int64_t stride, bool omit_nan);        \
    double central_moment(const double* x, std::int64_t n, std::int64_t stride, double center, \
                          int k, bool omit_nan, int scale);                                    \
    double central_moment(const float* x, std::int64_t n, std::int64_t stride, double center,  \
                          int k, bool omit_nan, int scale);                                    \
    }
GEARCORE_DECLARE_KERNELS(kernel_base)
GEARCORE_DECLARE_KERNELS(kernel_avx2)
#undef GEARCORE_DECLARE_KERNELS

}  // namespace gearcore::signal
