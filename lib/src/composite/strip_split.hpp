#pragma once
// Where the strips of a tile begin: equal rows, or rows balanced by the active pixels of
// every rank's layer (CompositeJob::balanceRows).
#include <cstdint>
#include <vector>

#include "sortboth/composite.hpp"

namespace sb::detail {

/// Rows per band of the balance histogram for an image of `height` rows: at most
/// kBalanceBands bands, so a rank's counts stay small (<= 1 KiB) at any size.
inline constexpr uint32_t kBalanceBands = 256;

/// n + 1 row boundaries (first 0, last rows) that split bands of `bandWeights` (band b
/// covers rows [rows * b / bands, rows * (b + 1) / bands)) into n strips of as equal
/// weight as band boundaries allow. All zero: equal rows. Pure integer arithmetic, so
/// every rank given the same weights computes the same split.
std::vector<uint32_t> balancedBoundaries(const std::vector<uint64_t>& bandWeights, uint32_t rows, uint32_t n);

/// Active pixels of each band of layer (a pixel is active when any colour byte is not 0).
std::vector<uint64_t> activePixelsPerBand(const Image& layer);

/// The strips of this composite, agreed by all ranks: stripRows, unless job.balanceRows
/// and job.sparse (dense pieces cost their rows, so equal rows are balanced already):
/// then every rank sends its per-band counts to every other (one message each) and all
/// split the summed counts with balancedBoundaries.
std::vector<uint32_t> stripBoundaries(Transport& t, const CompositeJob& job);

}  // namespace sb::detail
