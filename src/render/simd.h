/*
 * simd.h - the instruction sets of the table engines' kernels, and the
 * choice of one.
 *
 * The fixed engine (render/fixed/kernels.h) and the slope stage that both
 * table engines share keep one table of kernel pointers per set; the
 * portable C set defines the arithmetic and every other set reproduces it
 * bit for bit (tests/test_fixed.c and tests/test_gather.c run each set this
 * machine has against it).  A renderer picks its set once, when it is
 * made: the best one this build and this CPU can run, or the one named by
 * the environment variable REFLECT_KERNEL (c, sse2, avx2, avx512, neon; an
 * empty value counts as unset), for tests and diagnosis.
 */
#ifndef RENDER_SIMD_H
#define RENDER_SIMD_H

#include <stddef.h>

/* The sets this build can hold kernels for. */
#if defined(__x86_64__) || defined(__i386__)
#define SIMD_X86 1
#define SIMD_ARM_NEON 0
#elif defined(__ARM_NEON)
#define SIMD_X86 0
#define SIMD_ARM_NEON 1
#else
#define SIMD_X86 0
#define SIMD_ARM_NEON 0
#endif

typedef enum simd_set {
	SIMD_C,      /* portable C: the definition */
	SIMD_SSE2,   /* x86 */
	SIMD_AVX2,   /* x86 with AVX2 */
	SIMD_AVX512, /* x86 with AVX-512F and CD */
	SIMD_NEON,   /* aarch64, or 32-bit ARM built with NEON */
	SIMD_NSETS
} simd_set;

/* "c", "sse2", "avx2", "avx512", "neon". */
const char *simd_name(simd_set s);

/* 1 if this build has the set's kernels and this CPU runs them. */
int simd_available(simd_set s);

/* The fastest available set. */
simd_set simd_best(void);

/*
 * The set REFLECT_KERNEL names, or simd_best() when it is unset.  -1 with
 * errno EINVAL and a message naming REFLECT_KERNEL if the value is no set
 * or one this machine cannot run.
 */
int simd_choose(simd_set *out, char *err, size_t errlen);

#endif
