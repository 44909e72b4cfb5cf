/* test_gen_math.c — gen_sin / gen_cos (generator/gen_math.h) against the C
 * library's sin / cos, an independent implementation:
 *   - at most 1 ulp apart on random arguments in eight ranges from 1e-300
 *     to 8e5 (each is within 1 ulp of the exact value, so they can differ by
 *     one rounding) and on the doubles next to the multiples of pi/2 up to
 *     8e5, where the range reduction cancels hardest (results near 0 are
 *     compared in ulps of the library's result);
 *   - signed zeros, Inf and NaN give the library's answers; arguments beyond
 *     the reduction's range are the library's exactly;
 *   - gen_tanh against tanhl (the C library's extended-precision tanh, 64-bit
 *     significand: a reference about 2^-11 ulp of a double from the exact
 *     value) within 1.5 ulp on random arguments from 1e-300 to 30, on the
 *     doubles around its branch points 2^-28, 0.625 and 22, exactly odd,
 *     monotonic across the branch points, +-1 at +-Inf, NaN for NaN, and
 *     -0 kept. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "gen_math.h"
#include "test_check.h"

static double ulps(double a, double b)
{
  if (a == b)
    return 0.0;
  const double u = nextafter(fabs(b), INFINITY) - fabs(b);
  return fabs(a - b) / u;
}

/* |a - ref| in ulps of the double nearest ref */
static double ulps_exact(double a, long double ref)
{
  const double r = (double)ref;
  const double u = nextafter(fabs(r), INFINITY) - fabs(r);
  return (double)(fabsl((long double)a - ref) / u);
}

static uint64_t rng = 88172645463325252ull;
static double urand(void) /* [-1, 1) */
{
  rng ^= rng << 13;
  rng ^= rng >> 7;
  rng ^= rng << 17;
  return (double)(rng >> 11) / 9007199254740992.0 * 2.0 - 1.0;
}

int main(void)
{
  double ws = 0.0, wc = 0.0, xs = 0.0, xc = 0.0;
  long count = 0;
  const double range[] = {1e-300, 1e-8, 0.785, 3.2, 10.0, 100.0, 1e4, 8e5};
  for (int q = 0; q < 8; q++)
    for (int i = 0; i < 100000; i++) {
      const double x = urand() * range[q];
      const double es = ulps(gen_sin(x), sin(x)), ec = ulps(gen_cos(x), cos(x));
      if (es > ws) { ws = es; xs = x; }
      if (ec > wc) { wc = ec; xc = x; }
      count++;
    }
  for (long k = -520000; k <= 520000; k += 7) {
    double x = (double)k * 1.5707963267948966;
    x = nextafter(x, k & 1 ? INFINITY : -INFINITY);
    if (!(fabs(x) < 823549.0))
      continue;
    const double es = ulps(gen_sin(x), sin(x)), ec = ulps(gen_cos(x), cos(x));
    if (es > ws) { ws = es; xs = x; }
    if (ec > wc) { wc = ec; xc = x; }
    count++;
  }
  printf("%ld arguments: sin at most %.2f ulp from libm (x = %.17g), cos %.2f (x = %.17g)\n",
         count, ws, xs, wc, xc);
  CHECK(ws <= 1.0, "gen_sin is %.2f ulp from libm at %.17g", ws, xs);
  CHECK(wc <= 1.0, "gen_cos is %.2f ulp from libm at %.17g", wc, xc);

  CHECK(gen_sin(0.0) == 0.0 && !signbit(gen_sin(0.0)), "sin(+0)");
  CHECK(gen_sin(-0.0) == 0.0 && signbit(gen_sin(-0.0)), "sin(-0) keeps the sign");
  CHECK(gen_cos(0.0) == 1.0 && gen_cos(-0.0) == 1.0, "cos(0)");
  CHECK(isnan(gen_sin(INFINITY)) && isnan(gen_cos(-INFINITY)), "Inf gives NaN");
  CHECK(isnan(gen_sin(NAN)) && isnan(gen_cos(NAN)), "NaN gives NaN");
  const double big[] = {823550.0, -1e6, 1e22, 1e300};
  for (int i = 0; i < 4; i++)
    CHECK(gen_sin(big[i]) == sin(big[i]) && gen_cos(big[i]) == cos(big[i]),
          "beyond the reduction's range the library's value (%g)", big[i]);

  /* tanh */
  double wt = 0.0, xt = 0.0;
  long nt = 0;
  const double trange[] = {1e-300, 1e-8, 0.1, 0.625, 0.7, 2.0, 22.0, 30.0};
  for (int q = 0; q < 8; q++)
    for (int i = 0; i < 100000; i++) {
      const double x = urand() * trange[q];
      const double e = ulps_exact(gen_tanh(x), tanhl((long double)x));
      if (e > wt) { wt = e; xt = x; }
      CHECK(gen_tanh(-x) == -gen_tanh(x), "tanh is odd at %.17g", x);
      nt++;
    }
  const double bp[] = {0x1p-28, 0.625, 22.0};
  for (int b = 0; b < 3; b++) {
    double x = bp[b];
    for (int i = 0; i < 40; i++) x = nextafter(x, 0.0);
    double prev = gen_tanh(x);
    for (int i = 0; i < 80; i++) {
      const double e = ulps_exact(gen_tanh(x), tanhl((long double)x));
      if (e > wt) { wt = e; xt = x; }
      x = nextafter(x, INFINITY);
      const double v = gen_tanh(x);
      CHECK(v >= prev, "tanh not monotonic at %.17g (branch point %g)", x, bp[b]);
      prev = v;
      nt++;
    }
  }
  printf("%ld arguments: tanh at most %.2f ulp from tanhl (x = %.17g)\n", nt, wt, xt);
  CHECK(wt <= 1.5, "gen_tanh is %.2f ulp from tanhl at %.17g", wt, xt);
  CHECK(gen_tanh(0.0) == 0.0 && !signbit(gen_tanh(0.0)), "tanh(+0)");
  CHECK(gen_tanh(-0.0) == 0.0 && signbit(gen_tanh(-0.0)), "tanh(-0) keeps the sign");
  CHECK(gen_tanh(INFINITY) == 1.0 && gen_tanh(-INFINITY) == -1.0, "tanh(+-Inf) = +-1");
  CHECK(gen_tanh(1e300) == 1.0 && gen_tanh(-1e300) == -1.0, "tanh(+-1e300) = +-1");
  CHECK(isnan(gen_tanh(NAN)), "tanh(NaN) is NaN");

  if (failures == 0)
    printf("ok\n");
  return failures ? 1 : 0;
}
