/* test_bdf_finite.c — vec_all_finite (runtime/vec_finite.h), the check the
 * stepper applies to every residual and Newton matrix, against a loop of
 * isfinite(): special values (signed zeros and infinities, quiet and
 * signalling NaN payloads, the largest finite value, subnormals) at every
 * position of arrays of length 0..40 (the vectorised loop's remainders), and
 * random bit patterns. */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "test_check.h"
#include "vec_finite.h"

static double from_bits(uint64_t b)
{
    double x;
    memcpy(&x, &b, sizeof x);
    return x;
}

static int oracle(const double *v, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (!isfinite(v[i])) return 0;
    return 1;
}

int main(void)
{
    const uint64_t specials[] = {
        UINT64_C(0x0000000000000000), /* +0 */
        UINT64_C(0x8000000000000000), /* -0 */
        UINT64_C(0x0000000000000001), /* smallest subnormal */
        UINT64_C(0x000fffffffffffff), /* largest subnormal */
        UINT64_C(0x0010000000000000), /* DBL_MIN */
        UINT64_C(0x7fefffffffffffff), /* DBL_MAX */
        UINT64_C(0xffefffffffffffff), /* -DBL_MAX */
        UINT64_C(0x3ff0000000000000), /* 1 */
        UINT64_C(0x7ff0000000000000), /* +Inf */
        UINT64_C(0xfff0000000000000), /* -Inf */
        UINT64_C(0x7ff8000000000000), /* quiet NaN */
        UINT64_C(0xfff8000000000000), /* negative quiet NaN */
        UINT64_C(0x7ff0000000000001), /* signalling NaN payload */
        UINT64_C(0x7fffffffffffffff), /* all-ones NaN */
        UINT64_C(0xffffffffffffffff),
    };
    const int ns = (int)(sizeof specials / sizeof specials[0]);
    double v[41];
    long cases = 0;
    for (int n = 0; n <= 40; n++) {
        for (int i = 0; i < n; i++) v[i] = 0.5 + i;
        CHECK(vec_all_finite(v, (size_t)n) == 1, "length %d, all finite", n);
        for (int pos = 0; pos < n; pos++)
            for (int k = 0; k < ns; k++) {
                const double keep = v[pos];
                v[pos] = from_bits(specials[k]);
                const int want = oracle(v, (size_t)n), got = vec_all_finite(v, (size_t)n);
                CHECK(got == want, "length %d, position %d, bits %016llx: %d, isfinite says %d",
                      n, pos, (unsigned long long)specials[k], got, want);
                v[pos] = keep;
                cases++;
            }
    }
    /* random bit patterns (xorshift64), biased toward the top exponents */
    uint64_t x = UINT64_C(0x9e3779b97f4a7c15);
    int nonfinite = 0;
    for (int t = 0; t < 200000; t++) {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        uint64_t b = x;
        if (t % 2) b |= UINT64_C(0x7fe0000000000000); /* exponent 0x7fe or 0x7ff */
        const double d = from_bits(b);
        const int want = isfinite(d) ? 1 : 0;
        nonfinite += !want;
        CHECK(vec_all_finite(&d, 1) == want, "bits %016llx", (unsigned long long)b);
        cases++;
    }
    CHECK(nonfinite > 40000, "random patterns hit few non-finite values (%d)", nonfinite);
    printf("%ld cases (%d non-finite random patterns)%s\n", cases, nonfinite,
           failures ? "" : ": ok");
    return failures != 0;
}
