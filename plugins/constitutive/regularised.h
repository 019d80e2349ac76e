/* The exponential regularisation of a yield stress (Papanastasiou 1987),
 * shared by the visco-plastic laws of this folder:
 *
 *     tau_y (1 - exp(-m rate)) / rate = tau_y m f(m rate),
 *     f(x) = (1 - e^-x) / x,   f(0) = 1,
 *
 * evaluated without cancellation at small m rate, and its derivative
 *
 *     d/d rate [(1 - e^{-m rate}) / rate] = m^2 f'(x),
 *     f'(x) = -(1 - (1 + x) e^-x) / x^2,   f'(0) = -1/2.
 *
 * Header-only (static inline): each plugin is its own shared object. */
#ifndef BREACH_CONSTITUTIVE_REGULARISED_H
#define BREACH_CONSTITUTIVE_REGULARISED_H

#include <math.h>

/* [1] m rate below which f' comes from its series: the closed form loses
 * ~2 eps / x relative to cancellation, the series truncated after x^5 errs
 * by ~x^6 / 2880; both are ~1e-14 at x = 0.02 */
#define REGULARISED_SERIES_X 0.02

/* (1 - e^-x) / x for x >= 0, relative error ~eps for every x. */
static inline double regularised_f(double x)
{
  return x > 0 ? -expm1(-x) / x : 1.0;
}

/* -f'(x) = (1 - (1 + x) e^-x) / x^2 from its series, for
 * 0 <= x < REGULARISED_SERIES_X: the sum over k >= 2 of
 * (-1)^k (k - 1) / k! x^(k-2). */
static inline double regularised_mdf_series(double x)
{
  return 0.5 - x * (1.0 / 3 - x * (1.0 / 8 - x * (1.0 / 30 -
             x * (1.0 / 144 - x * (1.0 / 840)))));
}

/* [s] (1 - e^{-m rate}) / rate, the factor of the yield stress in the
 * apparent viscosity; its limit m at rate 0. */
static inline double regularised_g(double m, double rate)
{
  double x = m * rate;
  /* divided by the rate where it is not small, so that an overflowing
   * m rate still gives 1 / rate */
  return x > 1 ? -expm1(-x) / rate : m * regularised_f(x);
}

/* [s^2] d g / d rate, <= 0; -m^2 / 2 at rate 0. */
static inline double regularised_dg(double m, double rate)
{
  double x = m * rate;
  if (x < REGULARISED_SERIES_X) return -m * m * regularised_mdf_series(x);
  /* divided by rate twice rather than multiplied by m^2 / x^2, which
   * overflows for large m */
  return -(-expm1(-x) - x * exp(-x)) / rate / rate;
}

#endif
