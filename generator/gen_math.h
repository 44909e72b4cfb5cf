/* gen_math.h — sine and cosine for the emitted code and the runtime's hot
 * paths, and the hyperbolic tangent of the controller's saturations: inline,
 * so a sin and a cos of the same argument share one range reduction after
 * inlining, and without the libm call's rounding-mode save and restore.
 *
 * Method (Sun's fdlibm, the freely distributable reference libm: "Developed
 * at SunPro, a Sun Microsystems, Inc. business.  Permission to use, copy,
 * modify, and distribute this software is freely granted, provided that this
 * notice is preserved."): x = n pi/2 + (y + yy) with pi/2 split into
 * 33-bit parts (gen__rem_pio2), then the
 * degree-13 / degree-14 minimax kernels __kernel_sin / __kernel_cos on
 * [-pi/4, pi/4] (error below 1 ulp).  Arguments with |x| >= 2^19 pi/2
 * (about 8e5), infinities and NaN go to libm.  tests/test_gen_math.c checks
 * the result against libm (at most 1 ulp apart). */
#ifndef GEN_MATH_H
#define GEN_MATH_H

#include <math.h>

/* inlined at every use, so a sin and a cos of one argument share the work */
#if defined(__GNUC__) || defined(__clang__)
#define GEN_MATH_INLINE static inline
#else
#define GEN_MATH_INLINE static inline
#endif

GEN_MATH_INLINE double gen__ksin(double x, double y)
{
  const double S1 = -1.66666666666666324348e-01, S2 = 8.33333333332248946124e-03,
               S3 = -1.98412698298579493134e-04, S4 = 2.75573137070700676789e-06,
               S5 = -2.50507602534068634195e-08, S6 = 1.58969099521155010221e-10;
  const double z = x * x, v = z * x;
  const double r = S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)));
  return x - ((z * (0.5 * y - v * r) - y) - v * S1);
}

GEN_MATH_INLINE double gen__kcos(double x, double y)
{
  const double C1 = 4.16666666666666019037e-02, C2 = -1.38888888888741095749e-03,
               C3 = 2.48015872894767294178e-05, C4 = -2.75573143513906633035e-07,
               C5 = 2.08757232129817482790e-09, C6 = -1.13596475577881948265e-11;
  const double z = x * x;
  const double r = z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6)))));
  const double hz = 0.5 * z, w = 1.0 - hz;
  return w + (((1.0 - w) - hz) + (z * r - x * y));
}

/* x = n pi/2 + y + yy, |y| <= about pi/4; returns n mod 4.  Needs
 * |x| < 2^19 pi/2 (the caller checks).  pi/2 in 33-bit parts, so every
 * product fn * part is exact (|fn| < 2^20): two exact-sum steps carry about
 * 118 bits of pi/2; when they cancel to below 2^-49 |x| (x within a few
 * ulps of a multiple of pi/2; the second step's subtraction is then exact)
 * a third step carries 151 bits, as in fdlibm's __ieee754_rem_pio2. */
GEN_MATH_INLINE int gen__rem_pio2(double x, double *y, double *yy)
{
  const double invpio2 = 6.36619772367581382433e-01;
  const double pio2_1 = 1.57079632673412561417e+00;  /* first 33 bits of pi/2 */
  const double pio2_2 = 6.07710050630396597660e-11;  /* second 33 bits */
  const double pio2_2t = 2.02226624879595063154e-21; /* pi/2 - pio2_1 - pio2_2 */
  const double pio2_3 = 2.02226624871116645580e-21;  /* third 33 bits */
  const double pio2_3t = 8.47842766036889956997e-32; /* pi/2 - pio2_1 - pio2_2 - pio2_3 */
  const double magic = 6755399441055744.0;           /* 1.5 * 2^52: rounds to an integer */
  const double fn = (x * invpio2 + magic) - magic;
  double t = x - fn * pio2_1; /* exact */
  double w = fn * pio2_2;
  double r = t - w;
  w = fn * pio2_2t - ((t - r) - w);
  double hi = r - w;
  if (fabs(hi) < 1.7763568394002505e-15 * fabs(x)) { /* 2^-49 */
    t = r;
    w = fn * pio2_3;
    r = t - w;
    w = fn * pio2_3t - ((t - r) - w);
    hi = r - w;
  }
  *y = hi;
  *yy = (r - hi) - w;
  return (int)((long)fn & 3);
}

GEN_MATH_INLINE double gen_sin(double x)
{
  if (!(fabs(x) < 823549.6654)) /* 2^19 pi/2; Inf and NaN too */
    return sin(x);
  if (fabs(x) < 0.7853981633974483) /* pi/4 */
    return gen__ksin(x, 0.0);
  double y, yy;
  switch (gen__rem_pio2(x, &y, &yy)) {
  case 0: return gen__ksin(y, yy);
  case 1: return gen__kcos(y, yy);
  case 2: return -gen__ksin(y, yy);
  default: return -gen__kcos(y, yy);
  }
}

GEN_MATH_INLINE double gen_cos(double x)
{
  if (!(fabs(x) < 823549.6654))
    return cos(x);
  if (fabs(x) < 0.7853981633974483)
    return gen__kcos(x, 0.0);
  double y, yy;
  switch (gen__rem_pio2(x, &y, &yy)) {
  case 0: return gen__kcos(y, yy);
  case 1: return -gen__ksin(y, yy);
  case 2: return -gen__kcos(y, yy);
  default: return gen__ksin(y, yy);
  }
}

/* tanh: |x| < 0.625: x + x s P(s) / Q(s), s = x^2, with Cephes's rational
 * approximation (S. L. Moshier, Cephes Math Library, tanh.c; relative error
 * about 2e-16); 0.625 <= |x| < 22: 1 - 2 / (exp(2|x|) + 1); beyond: +-1
 * (|1 - tanh x| < 2^-63).  Within 1.5 ulp of the exact value (measured 1.3,
 * tests/test_gen_math.c). */
GEN_MATH_INLINE double gen_tanh(double x)
{
  const double ax = fabs(x);
  if (ax < 0.625) {
    if (ax < 0x1p-28) /* x^3 / 3 is below half an ulp of x; keeps -0 */
      return x;
    const double P0 = -9.64399179425052238628e-1, P1 = -9.92877231001918586564e1,
                 P2 = -1.61468768441708447952e3;
    const double Q1 = 1.12811678491632931402e2, Q2 = 2.23548839060100448583e3,
                 Q3 = 4.84406305325125486048e3;
    const double s = x * x;
    const double r = (P2 + s * (P1 + s * P0)) / (Q3 + s * (Q2 + s * (Q1 + s)));
    return x + x * s * r;
  }
  if (ax < 22.0)
    return copysign(1.0 - 2.0 / (exp(2.0 * ax) + 1.0), x);
  return ax == ax ? copysign(1.0, x) : x; /* +-1 for large x and +-Inf; NaN */
}

#endif /* GEN_MATH_H */
