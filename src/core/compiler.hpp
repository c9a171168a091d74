// Compiler-specific code, each behind a macro with a portable fallback: a -Dportable=true build
// (RAYPICK_PORTABLE) or a compiler other than GCC and Clang uses none of it, so that a port to
// another compiler or CPU starts from code that builds.
#pragma once

#if defined(__GNUC__) && !defined(RAYPICK_PORTABLE)
#define RP_ALWAYS_INLINE __attribute__((always_inline)) inline
#define RP_NOINLINE __attribute__((noinline))
#define RP_PREFETCH(address) __builtin_prefetch(address)
#define RP_PREFETCH_FOR_WRITE(address) __builtin_prefetch((address), 1)
#define RP_UNROLL_3 _Pragma("GCC unroll 3")
#else
#define RP_ALWAYS_INLINE inline
#define RP_NOINLINE
#define RP_PREFETCH(address) ((void)(address))
#define RP_PREFETCH_FOR_WRITE(address) ((void)(address))
#define RP_UNROLL_3
#endif

// Whether __builtin_cpu_supports can name this CPU's instruction sets (GCC and Clang on x86).
#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__)) && !defined(RAYPICK_PORTABLE)
#define RP_HAS_CPU_SUPPORTS 1
#else
#define RP_HAS_CPU_SUPPORTS 0
#endif

namespace rp {

// The widest instruction set this CPU has of those Embree is built for; "unknown" where the
// compiler cannot ask the CPU (a portable build), and Embree then picks alone.
inline const char* widest_isa_of_this_cpu() {
#if RP_HAS_CPU_SUPPORTS
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512cd") && __builtin_cpu_supports("avx512dq") &&
      __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vl"))
    return "avx512";
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") && __builtin_cpu_supports("bmi2")) return "avx2";
  if (__builtin_cpu_supports("avx")) return "avx";
  if (__builtin_cpu_supports("sse4.2")) return "sse4.2";
  return "sse2";
#else
  return "unknown";
#endif
}

}  // namespace rp

// Functions compiled for several instruction sets, one chosen at load by an ifunc resolver: by
// instruction set, not CPU model, so that every AVX-512 machine gets the widest. Off when the
// build asks (meson option target_clones=false): ThreadSanitizer's runtime crashes in the
// resolvers at load.
#if RP_HAS_CPU_SUPPORTS && defined(__ELF__) && !defined(RAYPICK_NO_TARGET_CLONES)
#define RAYPICK_TARGET_CLONES __attribute__((target_clones("default", "avx2", "avx512f")))
#else
#define RAYPICK_TARGET_CLONES
#endif
