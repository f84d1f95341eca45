// The marcher (thesis 3.2-3.3) under the rendering contract of docs/rendering-contract.md,
// written once for the GPU (shaders/march.comp) and the CPU reference (renderer/reference/).
// Before including this file each side defines the buffer accessors (among them sm_vertex: a
// point's x, y, z and its value in w, read together) and the two shell queries:
//   bool sm_find_exit(SM_SCENE scene, vec3 o, vec3 d, float tmin, out float t, out uint cluster, out uint prim,
//                     out uint entry)
//     the nearest shell triangle at t >= tmin that the ray leaves through (front faces culled);
//     entry: the triangle of the same cluster the ray last entered by before it, at t >= tmin,
//     where the search knows it, else SM_NO_ELEMENT;
//   bool sm_find_entry(SM_SCENE scene, vec3 o, vec3 d, float tmin, uint cluster, out uint prim)
//     the nearest triangle of that cluster at t >= tmin that the ray d leaves through, that is,
//     for the backward ray from an exit point, the face where the forward ray entered;
//   void sm_note_segment(FrameParams fp, uint steps, bool lost)
//     a segment marched that many elements, and lost its way (or used up fp.max_steps).
#ifndef SM_MARCH_H
#define SM_MARCH_H

#include "abi.h"
#include "interpolate.h"

// Which frames the marcher is compiled for: 0 unlit only, 1 lit only (fp.shading, thesis 3.4.1),
// 2 both, as fp.shading says. The GPU has a shader variant of each of the first two (march,
// march_lit, ...), so that unlit frames run, and compile, the marcher without the gradient probes
// in it; the CPU reference has both.
#ifndef SM_LIGHTING
#ifdef __cplusplus
#define SM_LIGHTING 2
#else
#define SM_LIGHTING 0
#endif
#endif

// A SIMD group's pass through a march loop: its lanes (added to stat simd) and those at work in
// it (stat lanes); counted by the benchmarks' variant only (SM_COUNT_STEPS), which defines it.
#ifndef SM_NOTE_LANES
#define SM_NOTE_LANES(lanes, simd)
#endif

// The marcher in pieces, each needing those before it.
#include "exit_faces.h"
#include "element_steps.h"
#include "sampling.h"
#include "segment_search.h"
#include "lighting.h"
#include "segment_march.h"
#include "fragment_lists.h"
#include "pixel.h"

#endif
