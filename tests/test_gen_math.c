/* test_gen_math.c — gen_sin / gen_cos (generator/gen_math.h) against the C
 * library's sin / cos, an independent implementation:
 *   - at most 1 ulp apart on random arguments in eight ranges from 1e-300
 *     to 8e5 (each is within 1 ulp of the exact value, so they can differ by
 *     one rounding) and on the doubles next to the multiples of pi/2 up to
 *     8e5, where the range reduction cancels hardest (results near 0 are
 *     compared in ulps of the library's result);
 *   - signed zeros, Inf and NaN give the library's answers; arguments beyond
 *     the reduction's range are the library's exactly. */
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
  if (failures == 0)
    printf("ok\n");
  return failures ? 1 : 0;
}
