/* Fields: declaration merging and conflicts, allocation, history shift and
 * exact rollback, particles, SUNDIALS views, non-finite traps. */
#include "ctx.h"
#include "fields.h"
#include "scene.h"
#include "test.h"

#include <nvector/nvector_serial.h>
#include <string.h>

static struct breach_field_spec spec(const char *name, enum breach_loc loc,
                                     int ncomp, int history, unsigned access,
                                     const char *unit)
{
  struct breach_field_spec s = {name, loc, ncomp, history, access, unit,
                                "test field"};
  return s;
}

static void test_declare(breach_ctx *ctx)
{
  breach_fields *fs = NULL;
  T_OK(ctx, breach_fields_create(ctx, &fs));
  struct breach_field_spec vel =
      spec("velocity", BREACH_LOC_NODE, -1, 1,
           BREACH_FIELD_WRITE | BREACH_FIELD_STATE, "m/s");
  T_OK(ctx, breach_fields_declare(fs, &vel, "fluid"));
  vel.history = 2;
  vel.access = BREACH_FIELD_READ;
  T_OK(ctx, breach_fields_declare(fs, &vel, "pfem2"));
  breach_field *v = breach_fields_find(fs, "velocity");
  T_CHECK(v != NULL);
  T_CHECK(breach_fields_count(fs) == 1);
  T_CHECK(breach_field_history(v) == 2);
  T_CHECK(breach_field_access(v) == (BREACH_FIELD_READ | BREACH_FIELD_WRITE |
                                     BREACH_FIELD_STATE));
  T_CHECK(strcmp(breach_field_declarers(v), "fluid, pfem2") == 0);
  T_CHECK(breach_field_is_vector(v));
  T_CHECK(breach_field_data(v, 0) == NULL); /* nothing before allocation */
  T_CHECK(breach_fields_find(fs, "pressure") == NULL);

  struct breach_field_spec por =
      spec("porosity", BREACH_LOC_NODE, 1, 0, BREACH_FIELD_READ, "1");
  T_OK(ctx, breach_fields_declare(fs, &por, "fluid"));
  por.ncomp = 2;
  T_ERR(ctx, breach_fields_declare(fs, &por, "pfem2"), BREACH_ERR_PLUGIN,
        "field 'porosity': pfem2 declares 2 components, fluid declares 1 "
        "component");
  por.ncomp = 1;
  por.loc = BREACH_LOC_ELEM;
  T_ERR(ctx, breach_fields_declare(fs, &por, "pfem2"), BREACH_ERR_PLUGIN,
        "field 'porosity': pfem2 declares it on elements, fluid on nodes");
  por.loc = BREACH_LOC_NODE;
  por.unit = "%";
  T_ERR(ctx, breach_fields_declare(fs, &por, "pfem2"), BREACH_ERR_PLUGIN,
        "pfem2 declares unit '%', fluid declares '1'");

  struct breach_field_spec bad = spec("bad name", BREACH_LOC_NODE, 1, 0, 0, "");
  T_ERR(ctx, breach_fields_declare(fs, &bad, "fluid"), BREACH_ERR_PLUGIN,
        "fluid declares field 'bad name'");
  bad = spec("deep", BREACH_LOC_NODE, 1, BREACH_FIELD_MAX_HISTORY + 1, 0, "");
  T_ERR(ctx, breach_fields_declare(fs, &bad, "fluid"), BREACH_ERR_PLUGIN,
        "with history 9");
  bad = spec("none", BREACH_LOC_NODE, 0, 0, 0, "");
  T_ERR(ctx, breach_fields_declare(fs, &bad, NULL), BREACH_ERR_PLUGIN,
        "kernel declares field 'none' with 0 components");

  T_OK(ctx, breach_fields_allocate(fs, 4, 2, 2));
  T_CHECK(breach_field_ncomp(v) == 2);
  T_ERR(ctx, breach_fields_declare(fs, &por, "late"), BREACH_ERR_PLUGIN,
        "late declares field 'porosity' after the fields were allocated");
  T_ERR(ctx, breach_fields_allocate(fs, 4, 2, 2), BREACH_ERR_INTERNAL,
        "already allocated");
  breach_fields_destroy(&fs);
  T_CHECK(fs == NULL);

  /* a vector of the mesh dimension against a fixed count: only known at
   * allocation */
  T_OK(ctx, breach_fields_create(ctx, &fs));
  struct breach_field_spec f = spec("force", BREACH_LOC_NODE, -1, 0, 0, "N");
  T_OK(ctx, breach_fields_declare(fs, &f, "fluid"));
  f.ncomp = 3;
  T_OK(ctx, breach_fields_declare(fs, &f, "pfem2"));
  T_ERR(ctx, breach_fields_allocate(fs, 4, 2, 2), BREACH_ERR_PLUGIN,
        "field 'force': pfem2 declares 3 components, fluid declares a vector "
        "(2 components in this 2D mesh)");
  breach_fields_destroy(&fs);
}

/* Fill every slot of a field with values that differ per slot and entry. */
static void fill(breach_field *f, double base)
{
  size_t n = (size_t)breach_field_count(f) * (size_t)breach_field_ncomp(f);
  for (int k = 0; k <= breach_field_history(f); k++) {
    double *d = breach_field_data(f, k);
    for (size_t i = 0; i < n; i++) d[i] = base + 100.0 * k + 0.1 * (double)i;
  }
}

static double *snapshot(breach_field *f)
{
  size_t n = (size_t)breach_field_count(f) * (size_t)breach_field_ncomp(f);
  int h = breach_field_history(f);
  double *s = calloc((size_t)(h + 1) * n + 1, sizeof *s);
  for (int k = 0; k <= h; k++)
    memcpy(s + (size_t)k * n, breach_field_data(f, k), n * sizeof *s);
  return s;
}

static bool same_as(breach_field *f, const double *s)
{
  size_t n = (size_t)breach_field_count(f) * (size_t)breach_field_ncomp(f);
  for (int k = 0; k <= breach_field_history(f); k++)
    if (memcmp(s + (size_t)k * n, breach_field_data(f, k), n * sizeof *s))
      return false;
  return true;
}

static void test_history(breach_ctx *ctx)
{
  breach_fields *fs = NULL;
  T_OK(ctx, breach_fields_create(ctx, &fs));
  struct breach_field_spec s =
      spec("velocity", BREACH_LOC_NODE, -1, 2, BREACH_FIELD_STATE, "m/s");
  T_OK(ctx, breach_fields_declare(fs, &s, "fluid"));
  s = spec("pressure", BREACH_LOC_NODE, 1, 0, BREACH_FIELD_STATE, "Pa");
  T_OK(ctx, breach_fields_declare(fs, &s, "fluid"));
  s = spec("stress", BREACH_LOC_ELEM, 3, 0,
           BREACH_FIELD_WRITE | BREACH_FIELD_RECOMPUTED, "Pa");
  T_OK(ctx, breach_fields_declare(fs, &s, "pfem2"));
  s = spec("level", BREACH_LOC_NODE, 1, 1, BREACH_FIELD_WRITE, "m");
  T_OK(ctx, breach_fields_declare(fs, &s, "fluid"));
  T_ERR(ctx, breach_fields_begin_step(fs), BREACH_ERR_INTERNAL,
        "before allocation");
  T_OK(ctx, breach_fields_allocate(fs, 5, 3, 2));

  breach_field *v = breach_fields_find(fs, "velocity");
  breach_field *p = breach_fields_find(fs, "pressure");
  breach_field *st = breach_fields_find(fs, "stress");
  breach_field *lv = breach_fields_find(fs, "level");
  T_CHECK(breach_field_count(v) == 5 && breach_field_ncomp(v) == 2);
  T_CHECK(breach_field_count(st) == 3 && breach_field_loc(st) == BREACH_LOC_ELEM);
  /* zero-filled, slots contiguous, nothing past the history depth */
  double *d0 = breach_field_data(v, 0);
  T_CHECK(breach_field_data(v, 1) == d0 + 10);
  T_CHECK(breach_field_data(v, 2) == d0 + 20);
  T_CHECK(breach_field_data(v, 3) == NULL && breach_field_data(v, -1) == NULL);
  bool zero = true;
  for (int i = 0; i < 30; i++) zero = zero && d0[i] == 0.0;
  T_CHECK(zero);
  /* 3 slots of 10 + backup of 10 (velocity), 5 + 5 (pressure), 9 (stress),
   * 2 slots of 5 + 5 (level) */
  T_CHECK(breach_fields_bytes(fs) == (40 + 10 + 9 + 15) * sizeof(double));

  fill(v, 1.0 / 3.0);
  fill(p, 7.0 / 3.0);
  fill(st, 11.0);
  fill(lv, 13.0 / 7.0);
  double *sv = snapshot(v), *sp = snapshot(p), *sl = snapshot(lv);

  T_OK(ctx, breach_fields_begin_step(fs));
  /* slot k <- k-1, slot 0 unchanged */
  T_CHECK(memcmp(breach_field_data(v, 0), sv, 10 * sizeof(double)) == 0);
  T_CHECK(memcmp(breach_field_data(v, 1), sv, 10 * sizeof(double)) == 0);
  T_CHECK(memcmp(breach_field_data(v, 2), sv + 10, 10 * sizeof(double)) == 0);
  T_CHECK(memcmp(breach_field_data(lv, 1), sl, 5 * sizeof(double)) == 0);
  /* the step writes slot 0 of everything (older slots are read-only) */
  breach_field_data(v, 0)[3] = -1.0;
  breach_field_data(p, 0)[4] = -2.0;
  breach_field_data(st, 0)[0] = -3.0;
  breach_field_data(lv, 0)[0] = -4.0;
  T_OK(ctx, breach_fields_rollback(fs));
  T_CHECK(same_as(v, sv));
  T_CHECK(same_as(p, sp));
  T_CHECK(same_as(lv, sl));
  /* recomputed by its writer and read by nobody else: left alone */
  T_CHECK(breach_field_data(st, 0)[0] == -3.0);
  T_ERR(ctx, breach_fields_rollback(fs), BREACH_ERR_INTERNAL,
        "rollback without a step to undo");

  /* two steps accepted, then one rejected */
  T_OK(ctx, breach_fields_begin_step(fs));
  breach_field_data(v, 0)[0] = 42.0;
  double *sv2 = snapshot(v);
  T_OK(ctx, breach_fields_begin_step(fs));
  T_CHECK(breach_field_data(v, 1)[0] == 42.0);
  T_CHECK(breach_field_data(v, 2)[0] == sv[0]);
  breach_field_data(v, 0)[0] = 43.0;
  T_OK(ctx, breach_fields_rollback(fs));
  T_CHECK(same_as(v, sv2));

  free(sv);
  free(sp);
  free(sl);
  free(sv2);
  breach_fields_destroy(&fs);
}

static void test_particles(breach_ctx *ctx)
{
  breach_fields *fs = NULL;
  T_OK(ctx, breach_fields_create(ctx, &fs));
  struct breach_field_spec s = spec("particle_position", BREACH_LOC_PARTICLE,
                                    -1, 0, BREACH_FIELD_STATE, "m");
  T_OK(ctx, breach_fields_declare(fs, &s, "pfem2"));
  s = spec("particle_velocity", BREACH_LOC_PARTICLE, -1, 1, 0, "m/s");
  T_OK(ctx, breach_fields_declare(fs, &s, "pfem2"));
  s = spec("particle_scratch", BREACH_LOC_PARTICLE, 1, 0, 0, "1");
  T_OK(ctx, breach_fields_declare(fs, &s, "pfem2"));
  T_ERR(ctx, breach_fields_resize_particles(fs, 3), BREACH_ERR_INTERNAL,
        "before the fields were allocated");
  T_OK(ctx, breach_fields_allocate(fs, 4, 2, 2));
  breach_field *x = breach_fields_find(fs, "particle_position");
  breach_field *u = breach_fields_find(fs, "particle_velocity");
  T_CHECK(breach_fields_particle_count(fs) == 0 && breach_field_count(x) == 0);
  T_CHECK(breach_field_data(x, 0) != NULL);
  T_ERR(ctx, breach_fields_resize_particles(fs, -1), BREACH_ERR_ARG,
        "particle count -1 is negative");

  T_OK(ctx, breach_fields_resize_particles(fs, 10));
  T_CHECK(breach_field_count(x) == 10 && breach_field_count(u) == 10);
  fill(x, 0.5);
  fill(u, 1.0 / 7.0);
  double *sx = snapshot(x), *su = snapshot(u);

  /* grow far past the capacity inside a step, then reject it */
  T_OK(ctx, breach_fields_begin_step(fs));
  T_OK(ctx, breach_fields_resize_particles(fs, 5000));
  T_CHECK(memcmp(breach_field_data(x, 0), sx, 20 * sizeof(double)) == 0);
  T_CHECK(breach_field_data(x, 0)[20] == 0.0 &&
          breach_field_data(x, 0)[9999] == 0.0);
  fill(x, -1.0);
  fill(u, -2.0);
  T_OK(ctx, breach_fields_rollback(fs));
  T_CHECK(breach_fields_particle_count(fs) == 10);
  T_CHECK(same_as(x, sx));
  T_CHECK(same_as(u, su));

  /* shrink and regrow inside a step: rollback still has every value */
  T_OK(ctx, breach_fields_begin_step(fs));
  T_OK(ctx, breach_fields_resize_particles(fs, 2));
  T_OK(ctx, breach_fields_resize_particles(fs, 12));
  T_CHECK(breach_field_data(x, 0)[4] == 0.0); /* new particles start at 0 */
  T_OK(ctx, breach_fields_rollback(fs));
  T_CHECK(same_as(x, sx));
  T_CHECK(same_as(u, su));

  /* geometric growth: few reallocations when growing one by one */
  int moves = 0;
  double *last = breach_field_data(x, 0);
  for (breach_idx n = 11; n <= 100000; n++) {
    T_OK(ctx, breach_fields_resize_particles(fs, n));
    if (breach_field_data(x, 0) != last) moves++;
    last = breach_field_data(x, 0);
  }
  T_CHECK_MSG(moves <= 12, "%d reallocations growing to 100000 particles",
              moves);
  T_CHECK(memcmp(breach_field_data(x, 0), sx, 20 * sizeof(double)) == 0);
  free(sx);
  free(su);
  breach_fields_destroy(&fs);
}

static void test_nvector(breach_ctx *ctx)
{
  breach_fields *fs = NULL;
  T_OK(ctx, breach_fields_create(ctx, &fs));
  struct breach_field_spec s =
      spec("velocity", BREACH_LOC_NODE, -1, 1, BREACH_FIELD_STATE, "m/s");
  T_OK(ctx, breach_fields_declare(fs, &s, "fluid"));
  breach_field *v = breach_fields_find(fs, "velocity");
  T_CHECK(breach_field_nvector(ctx, v, 0) == NULL);
  T_CHECK(strstr(breach_error_message(ctx), "not allocated yet") != NULL);
  breach_error_clear(ctx);
  T_OK(ctx, breach_fields_allocate(fs, 6, 4, 3));
  N_Vector nv = breach_field_nvector(ctx, v, 1);
  T_CHECK(nv != NULL);
  if (nv) {
    T_CHECK(N_VGetArrayPointer(nv) == breach_field_data(v, 1));
    T_CHECK(N_VGetLength(nv) == 18);
    N_VConst(2.5, nv);
    T_CHECK(breach_field_data(v, 1)[17] == 2.5);
    T_CHECK(breach_field_data(v, 0)[0] == 0.0);
    N_VDestroy(nv);
  }
  T_CHECK(breach_field_data(v, 1)[0] == 2.5); /* still ours */
  T_CHECK(breach_field_nvector(ctx, v, 2) == NULL);
  T_CHECK(strstr(breach_error_message(ctx), "no slot 2 (history 1)") != NULL);
  breach_error_clear(ctx);
  breach_fields_destroy(&fs);
}

static void test_check_finite(breach_ctx *ctx)
{
  /* a unit square of two triangles, built by hand */
  double x[] = {0, 0, 1, 0, 1, 1, 0, 1};
  breach_idx elem[] = {0, 1, 2, 0, 2, 3};
  struct breach_mesh mesh = {0};
  mesh.version = BREACH_MESH_VERSION;
  mesh.dim = 2;
  mesh.n_nodes = 4;
  mesh.n_elems = 2;
  mesh.x = x;
  mesh.elem = elem;

  breach_fields *fs = NULL;
  T_OK(ctx, breach_fields_create(ctx, &fs));
  struct breach_field_spec s =
      spec("velocity", BREACH_LOC_NODE, -1, 0, BREACH_FIELD_STATE, "m/s");
  T_OK(ctx, breach_fields_declare(fs, &s, "fluid"));
  s = spec("viscosity", BREACH_LOC_ELEM, 1, 0, 0, "Pa s");
  T_OK(ctx, breach_fields_declare(fs, &s, "pfem2"));
  s = spec("particle_phase", BREACH_LOC_PARTICLE, 1, 0, 0, "1");
  T_OK(ctx, breach_fields_declare(fs, &s, "pfem2"));
  s = spec("big", BREACH_LOC_NODE, 1, 0, 0, "1");
  T_OK(ctx, breach_fields_declare(fs, &s, "test"));
  T_OK(ctx, breach_fields_allocate(fs, 4, 2, 2));
  breach_field *v = breach_fields_find(fs, "velocity");
  breach_field *mu = breach_fields_find(fs, "viscosity");
  breach_field *ph = breach_fields_find(fs, "particle_phase");

  T_OK(ctx, breach_field_check_finite(ctx, &mesh, v, 0.0, "fluid"));
  breach_field_data(v, 0)[7] = NAN;
  breach_field_data(v, 0)[6] = 1.0;
  T_ERR(ctx, breach_field_check_finite(ctx, &mesh, v, 0.125, "fluid"),
        BREACH_ERR_NONFINITE,
        "fluid: field 'velocity' (component 1 of 2) is NaN at node 3 "
        "(x = 0, y = 1) at t = 0.125 s");
  breach_field_data(mu, 0)[1] = -INFINITY;
  T_ERR(ctx, breach_field_check_finite(ctx, &mesh, mu, 2.0, "pfem2"),
        BREACH_ERR_NONFINITE,
        "pfem2: field 'viscosity' is -inf at element 1 (centroid x = "
        "0.333333, y = 0.666667) at t = 2 s");
  T_OK(ctx, breach_fields_resize_particles(fs, 9));
  breach_field_data(ph, 0)[8] = INFINITY;
  T_ERR(ctx, breach_field_check_finite(ctx, &mesh, ph, 1.0, NULL),
        BREACH_ERR_NONFINITE,
        "kernel: field 'particle_phase' is +inf at particle 8 at t = 1 s");
  breach_fields_destroy(&fs);

  /* the first bad entry, whatever the thread count */
  const breach_idx n = 300000;
  T_OK(ctx, breach_fields_create(ctx, &fs));
  T_OK(ctx, breach_fields_declare(fs, &s, "test"));
  T_OK(ctx, breach_fields_allocate(fs, n, 1, 2));
  breach_field *big = breach_fields_find(fs, "big");
  breach_field_data(big, 0)[n - 5] = NAN;
  breach_field_data(big, 0)[123457] = NAN;
  breach_field_data(big, 0)[200001] = INFINITY;
  for (int threads = 1; threads <= 4; threads += 3) {
    breach_ctx_set_threads(ctx, threads);
    T_ERR(ctx, breach_field_check_finite(ctx, NULL, big, 0.0, "test"),
          BREACH_ERR_NONFINITE, "is NaN at node 123457 at t = 0 s");
  }
  breach_ctx_set_threads(ctx, 0);
  breach_fields_destroy(&fs);
}

/* The coupling contract: one writer, required reads written, optional
 * reads, bindings through views, what rollback restores. */
static void test_contract(breach_ctx *ctx)
{
  const unsigned W = BREACH_FIELD_WRITE, R = BREACH_FIELD_READ;
  breach_fields *fs = NULL;
  T_OK(ctx, breach_fields_create(ctx, &fs));
  breach_fields *water = NULL, *rock = NULL, *drag = NULL;
  T_OK(ctx, breach_fields_view_create(fs, "water", "s.yaml:3:5", NULL, &water));
  T_OK(ctx, breach_fields_view_create(fs, "rock", "s.yaml:9:5", NULL, &rock));
  struct breach_field_spec p = spec("water_pressure", BREACH_LOC_NODE, 1, 0, W, "Pa");
  T_OK(ctx, breach_fields_declare(water, &p, "ignored"));
  T_ERR(ctx, breach_fields_declare(rock, &p, "ignored"), BREACH_ERR_PLUGIN,
        "s.yaml:9:5: field 'water_pressure' has two writers: rock and water "
        "at s.yaml:3:5; a field has one writer");
  p.access = R;
  T_OK(ctx, breach_fields_declare(rock, &p, "ignored"));
  p.ncomp = 3;
  T_ERR(ctx, breach_fields_declare(rock, &p, "ignored"), BREACH_ERR_PLUGIN,
        "s.yaml:9:5: field 'water_pressure': rock declares 3 components, water "
        "at s.yaml:3:5 declares 1 component");
  p.ncomp = 1;
  p.loc = BREACH_LOC_ELEM;
  T_ERR(ctx, breach_fields_declare(rock, &p, "ignored"), BREACH_ERR_PLUGIN,
        "s.yaml:9:5: field 'water_pressure': rock declares it on elements, "
        "water at s.yaml:3:5 on nodes");
  /* an optional read nobody writes is allowed, and known to be unwritten */
  struct breach_field_spec opt =
      spec("seepage_drag", BREACH_LOC_NODE, -1, 0, R | BREACH_FIELD_OPTIONAL, "N/m^3");
  T_OK(ctx, breach_fields_declare(rock, &opt, "ignored"));
  T_OK(ctx, breach_fields_check_contract(fs));
  T_CHECK(!breach_field_has_writer(breach_fields_find(rock, "seepage_drag")));
  T_CHECK(breach_field_has_writer(breach_fields_find(rock, "water_pressure")));
  /* a required read nobody writes is refused with its reader's location */
  struct breach_field_spec req = spec("porosity", BREACH_LOC_NODE, 1, 0, R, "1");
  T_OK(ctx, breach_fields_declare(water, &req, "ignored"));
  T_ERR(ctx, breach_fields_check_contract(fs), BREACH_ERR_PLUGIN,
        "s.yaml:3:5: field 'porosity', which water reads, has no writer");
  breach_fields_destroy(&fs);

  /* bindings: two instances of one plugin write their own fields */
  breach_scene *scene = NULL;
  const char *text = "a: {out: out_a}\nb: {out: out_b}\nc: {oot: x}\n";
  T_OK(ctx, breach_scene_parse(ctx, "s.yaml", text, strlen(text), &scene));
  const breach_snode *root = breach_scene_root(scene);
  T_OK(ctx, breach_fields_create(ctx, &fs));
  T_OK(ctx, breach_fields_view_create(fs, "one", "s.yaml:1:1",
                                      breach_snode_get(root, "a"), &water));
  T_OK(ctx, breach_fields_view_create(fs, "two", "s.yaml:2:1",
                                      breach_snode_get(root, "b"), &rock));
  struct breach_field_spec out = spec("out", BREACH_LOC_ELEM, 1, 0, W, "1");
  T_OK(ctx, breach_fields_declare(water, &out, "ignored"));
  T_OK(ctx, breach_fields_declare(rock, &out, "ignored"));
  T_CHECK(breach_fields_find(fs, "out_a") && breach_fields_find(fs, "out_b"));
  T_CHECK(breach_fields_find(water, "out") == breach_fields_find(fs, "out_a"));
  T_CHECK(breach_fields_find(rock, "out") == breach_fields_find(fs, "out_b"));
  T_OK(ctx, breach_fields_check_contract(fs));
  /* a binding of a name the plugin never declares */
  T_OK(ctx, breach_fields_view_create(fs, "three", "s.yaml:3:1",
                                      breach_snode_get(root, "c"), &drag));
  T_OK(ctx, breach_fields_declare(drag, &out, "ignored"));
  T_ERR(ctx, breach_fields_check_contract(fs), BREACH_ERR_INPUT,
        "s.yaml:3:5: three: fields.oot binds a field the plugin does not "
        "declare (did you mean 'out'?)");
  breach_fields_destroy(&fs);

  /* rollback restores a field a plugin writes and another reads, also when
   * its writer recomputes it; a recomputed field nobody reads is left */
  T_OK(ctx, breach_fields_create(ctx, &fs));
  T_OK(ctx, breach_fields_view_create(fs, "w", "", NULL, &water));
  T_OK(ctx, breach_fields_view_create(fs, "r", "", NULL, &rock));
  struct breach_field_spec shared =
      spec("shared", BREACH_LOC_NODE, 1, 0, W | BREACH_FIELD_RECOMPUTED, "1");
  struct breach_field_spec own =
      spec("own", BREACH_LOC_NODE, 1, 0, W | BREACH_FIELD_RECOMPUTED, "1");
  struct breach_field_spec plain = spec("plain", BREACH_LOC_NODE, 1, 0, W, "1");
  T_OK(ctx, breach_fields_declare(water, &shared, "ignored"));
  T_OK(ctx, breach_fields_declare(water, &own, "ignored"));
  T_OK(ctx, breach_fields_declare(water, &plain, "ignored"));
  shared.access = R;
  T_OK(ctx, breach_fields_declare(rock, &shared, "ignored"));
  T_OK(ctx, breach_fields_allocate(fs, 3, 1, 2));
  breach_field *fsh = breach_fields_find(fs, "shared");
  breach_field *fown = breach_fields_find(fs, "own");
  breach_field *fpl = breach_fields_find(fs, "plain");
  T_CHECK(breach_field_restored(fsh) && !breach_field_restored(fown) &&
          breach_field_restored(fpl));
  T_OK(ctx, breach_fields_begin_step(fs));
  breach_field_data(fsh, 0)[1] = 5;
  breach_field_data(fown, 0)[1] = 6;
  breach_field_data(fpl, 0)[1] = 7;
  T_OK(ctx, breach_fields_rollback(fs));
  T_CHECK(breach_field_data(fsh, 0)[1] == 0 && breach_field_data(fpl, 0)[1] == 0);
  T_CHECK(breach_field_data(fown, 0)[1] == 6);
  breach_fields_destroy(&fs);
  breach_scene_destroy(&scene);
}

int main(void)
{
  breach_ctx *ctx = t_ctx();
  test_declare(ctx);
  test_history(ctx);
  test_particles(ctx);
  test_nvector(ctx);
  test_check_finite(ctx);
  test_contract(ctx);
  breach_ctx_destroy(&ctx);
  return t_done("fields");
}
