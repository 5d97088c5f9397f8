/*
 * simd.c - which kernel sets this machine runs, and REFLECT_KERNEL.
 */
#include "render/simd.h"
#include "base/err.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

static const char *const names[SIMD_NSETS] = { "c", "sse2", "avx2", "avx512",
						"neon" };

const char *simd_name(simd_set s)
{
	return (unsigned)s < SIMD_NSETS ? names[s] : "?";
}

int simd_available(simd_set s)
{
	switch (s) {
	case SIMD_C:
		return 1;
#if SIMD_X86
	case SIMD_SSE2:
		return __builtin_cpu_supports("sse2");
	case SIMD_AVX2:
		return __builtin_cpu_supports("avx2");
	case SIMD_AVX512:
		return __builtin_cpu_supports("avx512f") &&
		       __builtin_cpu_supports("avx512cd");
#endif
#if SIMD_ARM_NEON
	case SIMD_NEON:
		return 1;
#endif
	default:
		return 0;
	}
}

simd_set simd_best(void)
{
	static const simd_set order[] = { SIMD_AVX512, SIMD_AVX2, SIMD_SSE2,
					  SIMD_NEON };

	for (size_t k = 0; k < sizeof(order) / sizeof(order[0]); k++)
		if (simd_available(order[k]))
			return order[k];
	return SIMD_C;
}

int simd_choose(simd_set *out, char *err, size_t errlen)
{
	const char *v = getenv("REFLECT_KERNEL");
	char have[64] = "";

	*out = simd_best();
	if (!v || !*v)
		return 0;
	for (int s = 0; s < SIMD_NSETS; s++) {
		if (!simd_available((simd_set)s))
			continue;
		if (!strcmp(v, names[s])) {
			*out = (simd_set)s;
			return 0;
		}
		strcat(strcat(have, have[0] ? ", " : ""), names[s]);
	}
	errno = EINVAL;
	return err_set(err, errlen,
		       "REFLECT_KERNEL=%s: not a kernel set this machine runs "
		       "(it runs %s)", v, have);
}
