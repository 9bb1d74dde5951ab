#version 450
#extension GL_GOOGLE_include_directive : require
#include "dpbp_interface.glsl"
// One invocation per slot of every level that splits: the next pass's split ratio from
// the loads its two subtrees got. The same integer rule as correctedRatio() in
// partition/bisection.cpp, so both paths run the same passes bit for bit.
layout(local_size_x = 64) in;

const uint64_t kRatioScale = 1ul << 20;
const uint kFullGain = 4096u;

uint64_t larger(uint64_t a, uint64_t b) { return a > b ? a : b; }

// Brings a and b below 2^bits by the same right shift, keeping both at least 1.
void normalizePair(inout uint64_t a, inout uint64_t b, uint bits) {
  while ((larger(a, b) >> bits) != 0ul) { a >>= 1; b >>= 1; }
  a = larger(a, 1ul);
  b = larger(b, 1ul);
}

uint64_t leafLoadSum(uint first, uint count) {
  uint64_t sum = 0ul;
  for (uint j = first; j < first + count; ++j) sum += loads[j];
  return sum;
}

void main() {
  uint e = gl_GlobalInvocationID.x;
  if (e >= push.slotCount) return;  // slotCount: every slot of the levels that split
  Slot slot = slots[e];
  if (slot.kind != 1u) return;
  if (push.firstPass != 0u) slots[e].axis = regions[e].alongX != 0u ? 1u : 2u;
  uint64_t leftLoad = leafLoadSum(slot.firstLeaf, slot.leftLeaves);
  uint64_t rightLoad = leafLoadSum(slot.firstLeaf + slot.leftLeaves, slot.rightLeaves);
  if (leftLoad == 0ul || rightLoad == 0ul) return;
  normalizePair(leftLoad, rightLoad, 24u);
  uint64_t target = uint64_t(slot.target);
  uint64_t p = rightLoad * target, q = leftLoad * (kRatioScale - target);
  if (p == q) return;
  int sign = q > p ? 1 : -1;
  uint gain = slot.gain;
  if (slot.lastSign != 0) gain = sign != slot.lastSign ? gain / 2u : min(gain + max(gain / 4u, 1u), kFullGain);
  if (4ul * p > 11ul * q) { p = 11ul * q; q = 4ul * q; }
  else if (4ul * q > 11ul * p) { q = 11ul * p; p = 4ul * p; }
  normalizePair(p, q, 22u);
  uint64_t ratio = uint64_t(slot.leftWeight);
  uint64_t x = ratio * p, sum = x + (kRatioScale - ratio) * q;
  uint64_t full = (kRatioScale * x + sum / 2ul) / sum;
  uint64_t next = full >= ratio ? ratio + uint64_t(gain) * (full - ratio) / uint64_t(kFullGain)
                                : ratio - uint64_t(gain) * (ratio - full) / uint64_t(kFullGain);
  next = next < 1ul ? 1ul : (next > kRatioScale - 1ul ? kRatioScale - 1ul : next);
  slots[e].leftWeight = uint(next);
  slots[e].rightWeight = uint(kRatioScale - next);
  slots[e].gain = gain;
  slots[e].lastSign = sign;
}
