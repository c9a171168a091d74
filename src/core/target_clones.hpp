// Functions compiled for several instruction sets, one chosen at load by an ifunc resolver: by
// instruction set, not CPU model, so that every AVX-512 machine gets the widest. Off when the
// build asks (meson option target_clones=false): ThreadSanitizer's runtime crashes in the
// resolvers at load.
#pragma once

#ifdef RAYPICK_NO_TARGET_CLONES
#define RAYPICK_TARGET_CLONES
#else
#define RAYPICK_TARGET_CLONES __attribute__((target_clones("default", "avx2", "avx512f")))
#endif
