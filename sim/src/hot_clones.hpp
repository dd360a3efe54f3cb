#pragma once
// DRUMBEAT_HOT_CLONES: the engine's innermost loops are compiled twice, for x86-64 and for
// x86-64-v3 (AVX2, FMA, VEX encoding), and the loader picks the one the CPU runs (GCC function
// multiversioning, `target_clones`; docs/PERFORMANCE.md has the gain). Off where the
// compiler or the target lacks it, or where the whole build already targets AVX2.
//
// A cloned function must not let an exception out: GCC terminates the program when one
// unwinds through the clones' dispatcher. The cloned functions are noexcept and keep the first
// error for their caller.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__AVX2__)
#define DRUMBEAT_HOT_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define DRUMBEAT_HOT_CLONES
#endif
