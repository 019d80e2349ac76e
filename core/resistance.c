/* Resistance laws: evaluation with the kernel's fallbacks and checks.
 *
 * A law must provide `drop`; the kernel supplies the slope by finite
 * differences when the law has none, and the secant drop/|u| everywhere.
 * Every result is checked finite and non-negative so that a bad law or a
 * bad input point is named instead of spreading NaN through a solver. */
#include "ctx.h"
#include "kind.h"

#include <math.h>
#include <string.h>

/* [1] relative finite-difference step: a centred difference has truncation
 * error ~h^2 and round-off ~eps/h, balanced at h ~ cbrt(eps) |u| */
#define FD_REL_STEP 6.0554544523933395e-06 /* cbrt(DBL_EPSILON) */
/* [m/s] speed below which the step stops shrinking with |u|, so the
 * difference at |u| = 0 (one-sided) still has a step; well below seepage
 * speeds that matter in rockfill (mm/s and up) */
#define FD_SPEED_FLOOR 1e-3

/* The context scratch buffer this file uses for temporary arrays. */
#define RESISTANCE_SCRATCH "kernel/resistance"

enum { TMP_DROP, TMP_SLOPE, TMP_SPEED_HI, TMP_SPEED_LO, TMP_DROP_HI,
       TMP_DROP_LO, TMP_COUNT };

static const char *law_name(const struct breach_instance *law)
{
  return law->plugin && law->plugin->name ? law->plugin->name : "?";
}

/* Call a law's method and keep its message; a law that fails silently gets
 * one naming it. */
static int law_status(const struct breach_instance *law, int rc,
                      const char *method)
{
  if (rc != BREACH_OK && breach_error_code(law->ctx) == 0)
    BREACH_ERROR(law->ctx, rc, "resistance '%s': %s failed (%s)",
                 law_name(law), method, breach_status_name(rc));
  return rc;
}

static int check_inputs(const struct breach_instance *law,
                        const struct breach_resistance_batch *in)
{
  BREACH_CHECK(isfinite(in->density) && in->density > 0 &&
                   isfinite(in->viscosity) && in->viscosity > 0,
               law->ctx, BREACH_ERR_INPUT, "resistance '%s': fluid density "
               "%g kg/m^3 and viscosity %g Pa s must be positive",
               law_name(law), in->density, in->viscosity);
  for (size_t i = 0; i < in->n; i++) {
    double n = in->porosity[i], D = in->diameter[i], u = in->speed[i];
    BREACH_CHECK(n > 0 && n <= 1 && D > 0 && isfinite(D) && u >= 0 &&
                     isfinite(u),
                 law->ctx, BREACH_ERR_INPUT, "resistance '%s': bad input at "
                 "point %zu (n = %g in (0, 1], D = %g m > 0, |u| = %g m/s "
                 ">= 0)", law_name(law), i, n, D, u);
  }
  return BREACH_OK;
}

static int check_output(const struct breach_instance *law,
                        const struct breach_resistance_batch *in,
                        const double *v, const char *what, const char *unit)
{
  for (size_t i = 0; i < in->n; i++) {
    if (isfinite(v[i]) && v[i] >= 0) continue;
    char value[48];
    if (isfinite(v[i]))
      snprintf(value, sizeof value, "negative (%g %s)", v[i], unit);
    else
      snprintf(value, sizeof value, "%s", isnan(v[i]) ? "NaN" : "infinite");
    return BREACH_ERROR(law->ctx, BREACH_ERR_NONFINITE, "resistance '%s': "
                        "%s is %s at point %zu (n = %g, D = %g m, |u| = %g "
                        "m/s)", law_name(law), what, value, i,
                        in->porosity[i], in->diameter[i], in->speed[i]);
  }
  return BREACH_OK;
}

/* Slope by finite differences of drop, second order everywhere: centred
 * where u - h >= 0, otherwise (at and next to |u| = 0) the one-sided
 * three-point formula on u, u + h, u + 2h. */
static int slope_fd(const struct breach_instance *law,
                    const struct breach_resistance_methods *m,
                    const struct breach_resistance_batch *in,
                    const double *drop, double *tmp[TMP_COUNT], double *slope)
{
  size_t n = in->n;
  double *hi = tmp[TMP_SPEED_HI], *lo = tmp[TMP_SPEED_LO];
  for (size_t i = 0; i < n; i++) {
    double u = in->speed[i];
    double h = FD_REL_STEP * fmax(u, FD_SPEED_FLOOR);
    hi[i] = u + h;
    lo[i] = u - h >= 0 ? u - h : u + 2 * h;
  }
  struct breach_resistance_batch b = *in;
  b.speed = hi;
  BREACH_CALL(law_status(law, m->drop(law->state, &b, tmp[TMP_DROP_HI],
                                      law->ctx), "drop"));
  b.speed = lo;
  BREACH_CALL(law_status(law, m->drop(law->state, &b, tmp[TMP_DROP_LO],
                                      law->ctx), "drop"));
  const double *d_hi = tmp[TMP_DROP_HI], *d_lo = tmp[TMP_DROP_LO];
  for (size_t i = 0; i < n; i++) {
    double u = in->speed[i];
    if (lo[i] < u)
      slope[i] = (d_hi[i] - d_lo[i]) / (hi[i] - lo[i]);
    else
      slope[i] = (4 * d_hi[i] - 3 * drop[i] - d_lo[i]) / (2 * (hi[i] - u));
  }
  return BREACH_OK;
}

int breach_resistance_eval_sized(const struct breach_instance *law,
                             const struct breach_resistance_batch *in_given, size_t in_size,
                             const struct breach_resistance_result *out_given, size_t out_size)
{
  /* a caller built against an older minor passes shorter structures: the
   * members it does not know are zero */
  struct breach_resistance_batch in_full = {0};
  struct breach_resistance_result out_full = {0};
  memcpy(&in_full, in_given, in_size < sizeof in_full ? in_size : sizeof in_full);
  memcpy(&out_full, out_given, out_size < sizeof out_full ? out_size : sizeof out_full);
  const struct breach_resistance_batch *in = &in_full;
  const struct breach_resistance_result *out = &out_full;
  breach_ctx *ctx = law->ctx;
  const struct breach_plugin *p = law->plugin;
  BREACH_CHECK(p && p->kind == BREACH_KIND_RESISTANCE && p->methods, ctx,
               BREACH_ERR_ARG, "resistance '%s': not a resistance law",
               law_name(law));
  const struct breach_resistance_methods *m = p->methods;
  BREACH_CHECK(BREACH_HAS(m, drop), ctx, BREACH_ERR_PLUGIN,
               "resistance '%s': method table version %u without drop",
               law_name(law), (unsigned)m->head.version);
  if (in->n == 0) return BREACH_OK;
  BREACH_CALL(check_inputs(law, in));

  size_t n = in->n;
  bool has_zero = false;
  for (size_t i = 0; i < n && !has_zero; i++) has_zero = in->speed[i] == 0;
  bool want_slope = out->slope || (out->secant && has_zero);
  bool fd = want_slope && !BREACH_HAS(m, slope);

  double *buf = NULL;
  if (!out->drop || (want_slope && !out->slope) || fd) {
    buf = breach_scratch(ctx, RESISTANCE_SCRATCH, TMP_COUNT * n * sizeof *buf);
    if (!buf) return BREACH_ERR_NOMEM;
  }
  double *tmp[TMP_COUNT];
  for (int k = 0; k < TMP_COUNT; k++) tmp[k] = buf ? buf + k * n : NULL;
  double *drop = out->drop ? out->drop : tmp[TMP_DROP];
  double *slope = out->slope ? out->slope : tmp[TMP_SLOPE];

  /* a law's own message is kept; clear stale ones to tell them apart */
  breach_error_clear(ctx);
  BREACH_CALL(law_status(law, m->drop(law->state, in, drop, ctx), "drop"));
  BREACH_CALL(check_output(law, in, drop, "drop", "Pa/m"));
  if (want_slope) {
    if (fd)
      BREACH_CALL(slope_fd(law, m, in, drop, tmp, slope));
    else
      BREACH_CALL(law_status(law, m->slope(law->state, in, slope, ctx),
                             "slope"));
    BREACH_CALL(check_output(law, in, slope, "slope", "Pa s/m^2"));
  }
  if (out->secant) {
    for (size_t i = 0; i < n; i++)
      out->secant[i] = in->speed[i] > 0 ? drop[i] / in->speed[i] : slope[i];
    BREACH_CALL(check_output(law, in, out->secant, "secant", "Pa s/m^2"));
  }
  return BREACH_OK;
}

/* ------------------------------------------------------------------------ */
/* The kind */

static const struct breach_kind_member resistance_required[] = {
  BREACH_KIND_MEMBER(struct breach_resistance_methods, drop),
};

const struct breach_kind_info breach_kind_resistance = {
  .kind = BREACH_KIND_RESISTANCE,
  .name = "resistance",
  .version = BREACH_RESISTANCE_VERSION,
  .min_version = 2,
  .min_size = offsetof(struct breach_resistance_methods, drop) +
              sizeof(void (*)(void)),
  .required = resistance_required,
  .n_required = sizeof resistance_required / sizeof resistance_required[0],
  .is_law = true,
};
