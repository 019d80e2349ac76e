/* Constitutive laws: evaluation with the kernel's fallbacks and checks.
 *
 * A law must provide `viscosity`; the kernel supplies the derivatives by
 * finite differences when the law has none.  Inputs and outputs are checked
 * so that a bad strain rate coming from a diverging solver, or a law that
 * returns NaN or a non-positive viscosity, is named at its first point
 * instead of spreading through the structural solver.
 *
 * Temporary arrays live in two of the context's scratch slots, so that an
 * evaluation allocates nothing once the slots have grown to the batch size.
 * Consequently one context evaluates one batch at a time (not from several
 * threads at once). */
#include "ctx.h"
#include "kind.h"

#include <math.h>
#include <string.h>

/* [1] relative finite-difference step: a centred difference has truncation
 * error ~h^2 and round-off ~eps/h, balanced at h ~ cbrt(eps) x */
#define FD_REL_STEP 6.0554544523933395e-06 /* cbrt(DBL_EPSILON) */
/* [1/s] strain rate below which the rate step stops shrinking, so that the
 * difference at rate 0 still has a step; it keeps the step (6e-10 1/s)
 * below the regularisation scale 1/m of visco-plastic laws for m up to
 * ~1e6 s, and rockfill at such rates is at rest for any practical purpose */
#define FD_RATE_FLOOR 1e-4
/* [Pa] effective pressure below which the pressure step stops shrinking:
 * 1 Pa is the weight of well under a millimetre of rockfill, far below the
 * pressures (kPa and up) at which friction matters */
#define FD_PRESSURE_FLOOR 1.0

/* The context scratch buffers this file uses: shifted inputs, and the
 * viscosities evaluated at them. */
#define CONSTITUTIVE_SCRATCH_INPUT "kernel/constitutive-input"
#define CONSTITUTIVE_SCRATCH_VALUE "kernel/constitutive-value"

enum { IN_HI, IN_LO, IN_COUNT };
enum { VAL_MU, VAL_HI, VAL_LO, VAL_COUNT };

static const char *law_name(const struct breach_instance *law)
{
  return law->plugin && law->plugin->name ? law->plugin->name : "?";
}

/* Keep a law's own message; a law that fails silently gets one naming it. */
static int law_status(const struct breach_instance *law, int rc,
                      const char *method)
{
  if (rc != BREACH_OK && breach_error_code(law->ctx) == 0)
    BREACH_ERROR(law->ctx, rc, "constitutive '%s': %s failed (%s)",
                 law_name(law), method, breach_status_name(rc));
  return rc;
}

static const char *nonfinite_word(double v)
{
  return isnan(v) ? "NaN" : "infinite";
}

static int check_inputs(const struct breach_instance *law,
                        const struct breach_constitutive_batch *in)
{
  for (size_t i = 0; i < in->n; i++) {
    double r = in->strain_rate[i], p = in->pressure[i];
    if (!isfinite(r))
      return BREACH_ERROR(law->ctx, BREACH_ERR_NONFINITE, "constitutive "
                          "'%s': strain rate is %s at point %zu (pressure "
                          "%g Pa)", law_name(law), nonfinite_word(r), i, p);
    if (r < 0)
      return BREACH_ERROR(law->ctx, BREACH_ERR_INPUT, "constitutive '%s': "
                          "strain rate is %g at point %zu (must be >= 0 "
                          "1/s)", law_name(law), r, i);
    if (!isfinite(p))
      return BREACH_ERROR(law->ctx, BREACH_ERR_NONFINITE, "constitutive "
                          "'%s': pressure is %s at point %zu (strain rate "
                          "%g 1/s)", law_name(law), nonfinite_word(p), i, r);
  }
  return BREACH_OK;
}

/* Every value finite, and positive when `positive`; names the first bad
 * point with its inputs. */
static int check_output(const struct breach_instance *law,
                        const struct breach_constitutive_batch *in,
                        const double *v, const char *what, const char *unit,
                        bool positive)
{
  for (size_t i = 0; i < in->n; i++) {
    if (isfinite(v[i]) && (!positive || v[i] > 0)) continue;
    if (!isfinite(v[i]))
      return BREACH_ERROR(law->ctx, BREACH_ERR_NONFINITE, "constitutive "
                          "'%s': %s is %s at point %zu (strain rate %g 1/s, "
                          "pressure %g Pa)", law_name(law), what,
                          nonfinite_word(v[i]), i, in->strain_rate[i],
                          in->pressure[i]);
    return BREACH_ERROR(law->ctx, BREACH_ERR_PLUGIN, "constitutive '%s': %s "
                        "is not positive (%g %s) at point %zu (strain rate "
                        "%g 1/s, pressure %g Pa)", law_name(law), what, v[i],
                        unit, i, in->strain_rate[i], in->pressure[i]);
  }
  return BREACH_OK;
}

static int call_viscosity(const struct breach_instance *law,
                          const struct breach_constitutive_batch *in,
                          double *mu)
{
  const struct breach_constitutive_methods *m = law->plugin->methods;
  return law_status(law, m->viscosity(law->state, in, mu, law->ctx),
                    "viscosity");
}

/* d mu / d strain rate by differences of viscosity, second order
 * everywhere: centred where rate - h >= 0, otherwise (at and next to rate
 * 0) the one-sided three-point formula on r, r + h, r + 2h.  Step:
 * FD_REL_STEP max(rate, FD_RATE_FLOOR). */
static int drate_fd(const struct breach_instance *law,
                    const struct breach_constitutive_batch *in,
                    const double *mu, double *tin[IN_COUNT],
                    double *tval[VAL_COUNT], double *d)
{
  size_t n = in->n;
  double *hi = tin[IN_HI], *lo = tin[IN_LO];
  for (size_t i = 0; i < n; i++) {
    double r = in->strain_rate[i];
    double h = FD_REL_STEP * fmax(r, FD_RATE_FLOOR);
    hi[i] = r + h;
    lo[i] = r - h >= 0 ? r - h : r + 2 * h;
  }
  struct breach_constitutive_batch b = *in;
  b.strain_rate = hi;
  BREACH_CALL(call_viscosity(law, &b, tval[VAL_HI]));
  b.strain_rate = lo;
  BREACH_CALL(call_viscosity(law, &b, tval[VAL_LO]));
  const double *m_hi = tval[VAL_HI], *m_lo = tval[VAL_LO];
  for (size_t i = 0; i < n; i++) {
    double r = in->strain_rate[i];
    if (lo[i] < r)
      d[i] = (m_hi[i] - m_lo[i]) / (hi[i] - lo[i]);
    else
      d[i] = (4 * m_hi[i] - 3 * mu[i] - m_lo[i]) / (2 * (hi[i] - r));
  }
  return BREACH_OK;
}

/* d mu / d pressure by differences of viscosity.  Laws that depend on the
 * pressure clip it at 0, so a difference must not straddle 0: centred where
 * [p - h, p + h] lies on one side of it, otherwise one-sided three-point
 * towards the side of p (at p = 0: from above, compression).  Step:
 * FD_REL_STEP max(|p|, FD_PRESSURE_FLOOR). */
static int dpressure_fd(const struct breach_instance *law,
                        const struct breach_constitutive_batch *in,
                        const double *mu, double *tin[IN_COUNT],
                        double *tval[VAL_COUNT], double *d)
{
  size_t n = in->n;
  double *hi = tin[IN_HI], *lo = tin[IN_LO];
  for (size_t i = 0; i < n; i++) {
    double p = in->pressure[i];
    double h = FD_REL_STEP * fmax(fabs(p), FD_PRESSURE_FLOOR);
    bool straddles = p >= 0 ? p - h < 0 : p + h >= 0;
    double s = p >= 0 ? 1.0 : -1.0; /* side of p */
    hi[i] = straddles ? p + s * h : p + h;
    lo[i] = straddles ? p + 2 * s * h : p - h;
  }
  struct breach_constitutive_batch b = *in;
  b.pressure = hi;
  BREACH_CALL(call_viscosity(law, &b, tval[VAL_HI]));
  b.pressure = lo;
  BREACH_CALL(call_viscosity(law, &b, tval[VAL_LO]));
  const double *m_hi = tval[VAL_HI], *m_lo = tval[VAL_LO];
  for (size_t i = 0; i < n; i++) {
    double p = in->pressure[i];
    if (lo[i] < p && hi[i] > p)
      d[i] = (m_hi[i] - m_lo[i]) / (hi[i] - lo[i]);
    else
      d[i] = (4 * m_hi[i] - 3 * mu[i] - m_lo[i]) / (2 * (hi[i] - p));
  }
  return BREACH_OK;
}

int breach_constitutive_eval_sized(const struct breach_instance *law,
                             const struct breach_constitutive_batch *in_given, size_t in_size,
                             const struct breach_constitutive_result *out_given, size_t out_size)
{
  /* a caller built against an older minor passes shorter structures: the
   * members it does not know are zero */
  struct breach_constitutive_batch in_full = {0};
  struct breach_constitutive_result out_full = {0};
  memcpy(&in_full, in_given, in_size < sizeof in_full ? in_size : sizeof in_full);
  memcpy(&out_full, out_given, out_size < sizeof out_full ? out_size : sizeof out_full);
  const struct breach_constitutive_batch *in = &in_full;
  const struct breach_constitutive_result *out = &out_full;
  breach_ctx *ctx = law->ctx;
  const struct breach_plugin *p = law->plugin;
  BREACH_CHECK(p && p->kind == BREACH_KIND_CONSTITUTIVE && p->methods, ctx,
               BREACH_ERR_ARG, "constitutive '%s': not a constitutive law",
               law_name(law));
  const struct breach_constitutive_methods *m = p->methods;
  BREACH_CHECK(BREACH_HAS(m, viscosity), ctx, BREACH_ERR_PLUGIN,
               "constitutive '%s': method table version %u without "
               "viscosity", law_name(law), (unsigned)m->head.version);
  if (in->n == 0) return BREACH_OK;
  BREACH_CALL(check_inputs(law, in));

  size_t n = in->n;
  bool want_d = out->dmu_drate || out->dmu_dpressure;
  bool fd = want_d && !BREACH_HAS(m, derivatives);

  double *tin[IN_COUNT] = {NULL}, *tval[VAL_COUNT] = {NULL};
  if (!out->viscosity || fd) {
    double *v = breach_scratch(ctx, CONSTITUTIVE_SCRATCH_VALUE,
                               VAL_COUNT * n * sizeof *v);
    if (!v) return BREACH_ERR_NOMEM;
    for (int k = 0; k < VAL_COUNT; k++) tval[k] = v + k * n;
  }
  if (fd) {
    double *v = breach_scratch(ctx, CONSTITUTIVE_SCRATCH_INPUT,
                               IN_COUNT * n * sizeof *v);
    if (!v) return BREACH_ERR_NOMEM;
    for (int k = 0; k < IN_COUNT; k++) tin[k] = v + k * n;
  }
  double *mu = out->viscosity ? out->viscosity : tval[VAL_MU];

  /* a law's own message is kept; clear stale ones to tell them apart */
  breach_error_clear(ctx);
  BREACH_CALL(call_viscosity(law, in, mu));
  BREACH_CALL(check_output(law, in, mu, "viscosity", "Pa s", true));
  if (!want_d) return BREACH_OK;
  if (fd) {
    if (out->dmu_drate)
      BREACH_CALL(drate_fd(law, in, mu, tin, tval, out->dmu_drate));
    if (out->dmu_dpressure)
      BREACH_CALL(dpressure_fd(law, in, mu, tin, tval, out->dmu_dpressure));
  } else {
    BREACH_CALL(law_status(law, m->derivatives(law->state, in,
                                               out->dmu_drate,
                                               out->dmu_dpressure, ctx),
                           "derivatives"));
  }
  if (out->dmu_drate)
    BREACH_CALL(check_output(law, in, out->dmu_drate, "d viscosity / d "
                             "strain rate", "Pa s^2", false));
  if (out->dmu_dpressure)
    BREACH_CALL(check_output(law, in, out->dmu_dpressure, "d viscosity / d "
                             "pressure", "s", false));
  return BREACH_OK;
}

/* ------------------------------------------------------------------------ */
/* The kind */

static const struct breach_kind_member constitutive_required[] = {
  BREACH_KIND_MEMBER(struct breach_constitutive_methods, viscosity),
};

const struct breach_kind_info breach_kind_constitutive = {
  .kind = BREACH_KIND_CONSTITUTIVE,
  .name = "constitutive",
  .version = BREACH_CONSTITUTIVE_VERSION,
  .min_version = 2,
  .min_size = offsetof(struct breach_constitutive_methods, viscosity) +
              sizeof(void (*)(void)),
  .required = constitutive_required,
  .n_required = sizeof constitutive_required / sizeof constitutive_required[0],
  .is_law = true,
};
