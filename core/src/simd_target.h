// Which instruction set the SIMD code of inverse kinematics (lanes.h and what uses it) is compiled for, as an
// inline namespace around that code: core/CMakeLists.txt compiles those files twice, for the baseline target and
// with AVX2, and inverse_kinematics.cc picks one at run time (ik_candidates.h). The namespace keeps the two builds'
// functions and types apart (they differ in layout and code), so neither can stand in for the other at link time.
#pragma once

// RMC_SIMD_ENTRY(Name) is the name of the current build's entry point: NameAvx2 or NameBaseline. The build is named
// by core/CMakeLists.txt (RMC_SIMD_BUILD_AVX2), not by __AVX2__: a baseline compiled with -march=native is still the
// baseline (lanes.h then uses AVX2 registers in both).
#if defined(RMC_SIMD_BUILD_AVX2)
#define RMC_SIMD_NAMESPACE avx2
#define RMC_SIMD_ENTRY(name) name##Avx2
#else
#define RMC_SIMD_NAMESPACE baseline
#define RMC_SIMD_ENTRY(name) name##Baseline
#endif
