#version 450
#extension GL_GOOGLE_include_directive : require
#include "dpbp_interface.glsl"
// One workgroup per slot: prefix sums of the histograms (scan) and the cut where
// L(c) : R(c) best matches the ratio (reduction). Same integer rule as partition/dpbp_cut.cpp:
// least |L*right - R*left|, then nearest the proportional cut, then the smaller c.
layout(local_size_x = 256) in;

shared uint64_t chunkStart[256];
shared uint64_t chunkEnd[256];
shared uint64_t bestError[256];
shared uint bestDistance[256];
shared uint bestCut[256];

bool better(uint64_t e, uint d, uint c, uint64_t e2, uint d2, uint c2) {
  return e < e2 || (e == e2 && (d < d2 || (d == d2 && c < c2)));
}

void main() {
  uint s = gl_WorkGroupID.x;
  uint t = gl_LocalInvocationID.x;
  uint index = push.level * push.maxSlots + s;
  Slot slot = slots[index];
  Region r = regions[index];
  bool splits = slot.kind == 1u && r.span > 0u;
  uint span = splits ? r.span : 0u;
  uint chunk = (span + 255u) / 256u;
  uint begin = min(t * chunk, span), end = min(begin + chunk, span);
  uint base = s * push.maxLength;
  uint64_t sumStart = 0ul, sumEnd = 0ul;
  for (uint x = begin; x < end; ++x) { sumStart += histStart[base + x]; sumEnd += histEnd[base + x]; }
  chunkStart[t] = sumStart;
  chunkEnd[t] = sumEnd;
  barrier();
  if (t == 0u) {  // exclusive scan of the 256 chunk sums; the last holds the totals
    uint64_t a = 0ul, b = 0ul;
    for (uint k = 0u; k < 256u; ++k) {
      uint64_t ca = chunkStart[k], cb = chunkEnd[k];
      chunkStart[k] = a; chunkEnd[k] = b;
      a += ca; b += cb;
    }
    bestError[0] = b;  // total end weight, borrowed until the reduction
  }
  barrier();
  uint64_t totalEnd = bestError[0];
  barrier();
  uint64_t left = chunkStart[t];      // sum of start[0 .. begin-1]
  uint64_t endBefore = chunkEnd[t];   // sum of end[0 .. begin-1]
  uint64_t myError = 0xFFFFFFFFFFFFFFFFul;
  uint myDistance = 0xFFFFFFFFu, myCut = 0xFFFFFFFFu;
  for (uint c = begin; c < end; ++c) {
    // At cut c: L = sum start[0..c-1], R = sum end[c..] = total - sum end[0..c-1].
    if (c >= r.minCut && c <= r.maxCut) {
      uint64_t right = totalEnd - endBefore;
      int64_t diff = int64_t(left * uint64_t(slot.rightWeight)) - int64_t(right * uint64_t(slot.leftWeight));
      uint64_t error = uint64_t(diff < 0l ? -diff : diff);
      uint distance = c > r.proportional ? c - r.proportional : r.proportional - c;
      if (better(error, distance, c, myError, myDistance, myCut)) { myError = error; myDistance = distance; myCut = c; }
    }
    left += histStart[base + c];
    endBefore += histEnd[base + c];
  }
  bestError[t] = myError;
  bestDistance[t] = myDistance;
  bestCut[t] = myCut;
  barrier();
  if (t == 0u && splits) {
    for (uint k = 1u; k < 256u; ++k) {
      if (better(bestError[k], bestDistance[k], bestCut[k], bestError[0], bestDistance[0], bestCut[0])) {
        bestError[0] = bestError[k]; bestDistance[0] = bestDistance[k]; bestCut[0] = bestCut[k];
      }
    }
    regions[index].cut = bestCut[0];
  }
}
