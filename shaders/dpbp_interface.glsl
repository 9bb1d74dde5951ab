// Buffers and push constants shared by the DPBP kernels; mirrors partition/dpbp_gpu_partitioner.cpp.
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require

struct Interval { uint x0; uint x1; uint y0; uint y1; uint weight; };
// One slot of one level: a rate-tree node that splits (kind 1) or a finished leaf carried
// down unchanged (kind 0). leftWeight : rightWeight is this pass's split ratio; target,
// gain and lastSign are the feedback's state (partition/bisection.hpp FeedbackState).
struct Slot { uint kind; uint parent; uint side; uint child0; uint child1; uint leftLeaves; uint rightLeaves; uint leftWeight;
              uint rightWeight; uint axis; uint firstLeaf; uint target; uint gain; int lastSign; uint pad0; uint pad1; };
              // axis: 0 longer side, 1 x, 2 y
struct Region { uint x; uint y; uint w; uint h; uint alongX; uint span; uint minCut; uint maxCut; uint proportional; uint cut;
                uint pad0; uint pad1; };

layout(std430, binding = 0) readonly buffer Intervals { Interval intervals[]; };
layout(std430, binding = 1) buffer PairsA { uvec2 pairsA[]; };   // (interval, slot)
layout(std430, binding = 2) buffer PairsB { uvec2 pairsB[]; };
layout(std430, binding = 3) buffer Counters { uint pairCount[16]; uint failed; uint overflow; };
layout(std430, binding = 4) buffer Slots { Slot slots[]; };               // [level * maxSlots + slot]
layout(std430, binding = 5) buffer Regions { Region regions[]; };         // [level * maxSlots + slot]
layout(std430, binding = 6) buffer HistStart { uint64_t histStart[]; };  // [slot * maxLength + x]
layout(std430, binding = 7) buffer HistEnd { uint64_t histEnd[]; };
layout(std430, binding = 8) buffer Indirect { uvec4 dispatchArgs[]; };   // per level: x, y, z, unused
layout(std430, binding = 9) buffer Loads { uint64_t loads[]; };         // per leaf (node): weight of its units

layout(push_constant) uniform DpbpPush {
  uint level;
  uint slotCount;     // slots at this level
  uint maxSlots;
  uint maxLength;
  uint capacity;      // pairs each pair buffer holds
  uint inputIsA;      // this level reads pairsA (and writes pairsB), or the other way round
  uint frameWidth;
  uint frameHeight;
  uint firstPass;     // dpbp_feedback: also fix each node's cut axis to the one this pass took
} push;

uvec2 readPair(uint i) { return push.inputIsA != 0 ? pairsA[i] : pairsB[i]; }
void writePair(uint i, uvec2 p) { if (push.inputIsA != 0) pairsB[i] = p; else pairsA[i] = p; }

// The interval's extent along the region's cut axis, relative to it and clamped into it.
uvec2 extentAlong(Interval s, Region r) {
  uint origin = r.alongX != 0 ? r.x : r.y;
  uint lo = r.alongX != 0 ? s.x0 : s.y0;
  uint hi = r.alongX != 0 ? s.x1 : s.y1;
  uint a = lo > origin ? lo - origin : 0u;
  uint b = hi - origin;
  return uvec2(min(a, r.span - 1u), min(b, r.span - 1u));
}
