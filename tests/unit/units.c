/* Units: conversions between unit expressions and the refusals. */
#include "scene.h"
#include "test.h"

#include <string.h>

static double factor(breach_ctx *ctx, const char *from, const char *to)
{
  double f = NAN;
  T_OK(ctx, breach_unit_factor(ctx, from, to, &f));
  return f;
}

int main(void)
{
  breach_ctx *ctx = t_ctx();
  const double tight = 1e-15;

  /* lengths, with prefixes that must not be misread */
  T_CLOSE(factor(ctx, "mm", "m"), 1e-3, tight);
  T_CLOSE(factor(ctx, "m", "mm"), 1e3, 1e-12);
  T_CLOSE(factor(ctx, "km", "m"), 1e3, tight);
  T_CLOSE(factor(ctx, "cm", "mm"), 10.0, 1e-14);
  T_CLOSE(factor(ctx, "um", "m"), 1e-6, tight);
  T_CLOSE(factor(ctx, "\xc2\xb5m", "mm"), 1e-3, tight);
  T_CLOSE(factor(ctx, "m", "m"), 1.0, 0.0);

  /* mass: the SI unit has a prefix of its own */
  T_CLOSE(factor(ctx, "g", "kg"), 1e-3, tight);
  T_CLOSE(factor(ctx, "mg", "kg"), 1e-6, tight);

  /* time: "min" is the minute, "ms" the millisecond */
  T_CLOSE(factor(ctx, "min", "s"), 60.0, 0.0);
  T_CLOSE(factor(ctx, "h", "min"), 60.0, 1e-12);
  T_CLOSE(factor(ctx, "ms", "s"), 1e-3, tight);

  /* discharge and volumes */
  T_CLOSE(factor(ctx, "l/s", "m^3/s"), 1e-3, tight);
  T_CLOSE(factor(ctx, "L/min", "m^3/s"), 1e-3 / 60.0, tight);
  T_CLOSE(factor(ctx, "mL", "m^3"), 1e-6, 1e-20);
  T_CLOSE(factor(ctx, "m^3 s^-1", "l/s"), 1e3, 1e-12);
  T_CLOSE(factor(ctx, "m*m*m/s", "m^3/s"), 1.0, tight);

  /* derived units */
  T_CLOSE(factor(ctx, "kPa", "Pa"), 1e3, 0.0);
  T_CLOSE(factor(ctx, "MPa", "kPa"), 1e3, 1e-12);
  T_CLOSE(factor(ctx, "N/m^2", "Pa"), 1.0, tight);
  T_CLOSE(factor(ctx, "kg/(m s^2)", "Pa"), 1.0, tight);
  T_CLOSE(factor(ctx, "Pa s", "kg/m/s"), 1.0, tight);
  T_CLOSE(factor(ctx, "mPa s", "Pa s"), 1e-3, tight);
  T_CLOSE(factor(ctx, "g/cm^3", "kg/m^3"), 1e3, 1e-12);
  T_CLOSE(factor(ctx, "J/s", "W"), 1.0, tight);
  T_CLOSE(factor(ctx, "kN", "kg m/s^2"), 1e3, 0.0);

  /* angles and plain numbers */
  T_CLOSE(factor(ctx, "deg", "rad"), M_PI / 180.0, tight);
  T_CLOSE(factor(ctx, "rad", "deg"), 180.0 / M_PI, 1e-12);
  T_CLOSE(factor(ctx, "\xc2\xb0", "deg"), 1.0, 0.0);
  T_CLOSE(factor(ctx, "%", "1"), 0.01, tight);
  T_CLOSE(factor(ctx, "", "1"), 1.0, 0.0);
  T_CLOSE(factor(ctx, "m/m", ""), 1.0, 0.0);
  T_CLOSE(factor(ctx, "1/min", "1/s"), 1.0 / 60.0, tight);

  double f = 0;
  T_ERR(ctx, breach_unit_factor(ctx, "kg", "m", &f), BREACH_ERR_INPUT,
        "unit 'kg' is not a length (expected m)");
  T_ERR(ctx, breach_unit_factor(ctx, "m/s", "m/s^2", &f), BREACH_ERR_INPUT,
        "unit 'm/s' is not an acceleration (expected m/s^2)");
  T_ERR(ctx, breach_unit_factor(ctx, "deg", "1", &f), BREACH_ERR_INPUT,
        "unit 'deg' is not dimensionless");
  T_ERR(ctx, breach_unit_factor(ctx, "m^5", "kg^2 s", &f), BREACH_ERR_INPUT,
        "unit 'm^5' cannot be converted to 'kg^2 s'");
  T_ERR(ctx, breach_unit_factor(ctx, "furlong", "m", &f), BREACH_ERR_INPUT,
        "unknown unit 'furlong' in 'furlong'");
  T_ERR(ctx, breach_unit_factor(ctx, "kmin", "s", &f), BREACH_ERR_INPUT,
        "unknown unit 'kmin'");
  T_ERR(ctx, breach_unit_factor(ctx, "m^x", "m", &f), BREACH_ERR_INPUT,
        "expected an integer power");
  T_ERR(ctx, breach_unit_factor(ctx, "m^99", "m", &f), BREACH_ERR_INPUT,
        "expected an integer power");
  T_ERR(ctx, breach_unit_factor(ctx, "(m/s", "m/s", &f), BREACH_ERR_INPUT,
        "missing ')'");
  T_ERR(ctx, breach_unit_factor(ctx, "m)", "m", &f), BREACH_ERR_INPUT,
        "unmatched ')'");
  T_ERR(ctx, breach_unit_factor(ctx, "((((((m))))))", "m", &f),
        BREACH_ERR_INPUT, "nested deeper");
  T_ERR(ctx, breach_unit_factor(ctx, "m + s", "m", &f), BREACH_ERR_INPUT,
        "unexpected '+'");
  T_CHECK(f == 0);

  breach_ctx_destroy(&ctx);
  return t_done("units");
}
