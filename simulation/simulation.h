#pragma once

// d3p::simulation: synthetic studios and bodies with known answers. It is
// what `d3p studio simulate` writes, the independent truth the tests check
// against, and the baselines the benchmarks compare with. Everything here is
// deterministic: the same options and seeds give the same bytes, and every
// random choice is either recorded in the truth it returns or fixed by a
// seed the caller passes and writes down.
//
// What is simulated, and what seeds it:
//
// - studio.h: N cameras on a ring round a 4 m room, intrinsics and distortion
//   varied per camera (StudioOptions::seed, 1); a walking kinematic figure, or
//   the body model driven by a BVH clip (no randomness); 2D detections with
//   Gaussian noise, outliers, misses, left/right swaps in one view and
//   spurious people, what was done returned as truth (DetectionNoiseOptions::
//   seed, 7).
// - synthetic_body.h: a skinned capsule body round any skeleton with a
//   random sparse shape basis (CapsuleBody's `seed`).
// - cpu_raster.h: a plain z-buffer rasteriser through the full camera model,
//   the label renderer's truth and benchmark baseline (no randomness).
//
// Units and frames follow docs/conventions.md: metres, world z up with the
// floor at z = 0, pixels with (0, 0) the centre of the top-left pixel.

#include "simulation/cpu_raster.h"
#include "simulation/studio.h"
#include "simulation/synthetic_body.h"
