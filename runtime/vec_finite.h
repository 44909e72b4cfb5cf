/* vec_finite.h — whether every element of a double array is finite.
 *
 * A value is Inf or NaN exactly when its exponent bits are all ones, that is
 * when (bits & exponent mask) + (1 << 52) carries into the sign bit.  The
 * test ORs those sums over the array with integer and / add / or, which the
 * compiler vectorises even for SSE2 (isfinite() per element with an early
 * exit is not vectorised), so the per-residual and per-matrix checks cost
 * about one instruction per element.  Same answer as a loop of isfinite(). */
#ifndef VEC_FINITE_H
#define VEC_FINITE_H

#include <stddef.h>
#include <stdint.h>
#include <string.h>

static inline int vec_all_finite(const double *v, size_t n)
{
    const uint64_t e = UINT64_C(0x7ff0000000000000), one = UINT64_C(1) << 52;
    uint64_t acc = 0;
    for (size_t i = 0; i < n; i++) {
        uint64_t b;
        memcpy(&b, &v[i], sizeof b);
        acc |= (b & e) + one;
    }
    return (acc >> 63) == 0;
}

#endif
