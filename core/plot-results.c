/* A run's run.h5 read back for plotting: the mesh, the output times, the
 * fields and particles of one output step (layout in docs/output.md). */
#include <hdf5.h>

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "ctx.h"
#include "mesh.h"
#include "output.h"
#include "plot.h"
#include "scene.h"

/* Longest field or group name read from the file. */
#define RESULTS_NAME_MAX 128
/* Field names listed in an error message about an unknown field. */
#define RESULTS_LIST_MAX 12

struct breach_results {
  breach_ctx *ctx;
  char *path;            /* RUN_DIR/run.h5 */
  hid_t file;
  int dim;
  struct breach_mesh *mesh;
  size_t n_steps;
  double *times;         /* [s] per step, in file order */
  char (*groups)[32];    /* step group names */
  char unit[64];         /* breach_results_unit's answer */
};

static int h5_fail(breach_results *r, const char *doing)
{
  char what[256];
  return BREACH_ERROR(r->ctx, BREACH_ERR_IO, "%s: cannot read %s: %s", r->path,
                      doing, breach_h5_what(what, sizeof what));
}

/* A 1-D or 2-D double dataset; expect_rows (or (size_t)-1 for any) is
 * checked against its first dimension. */
static int read_doubles(breach_results *r, hid_t loc, const char *name,
                        size_t expect_rows, size_t *rows, size_t *cols,
                        double **out)
{
  hid_t ds = H5Dopen2(loc, name, H5P_DEFAULT);
  if (ds < 0) return h5_fail(r, name);
  hid_t space = H5Dget_space(ds);
  hsize_t dims[2] = {0, 1};
  int rank = space >= 0 ? H5Sget_simple_extent_ndims(space) : -1;
  bool ok = rank >= 1 && rank <= 2 && H5Sget_simple_extent_dims(space, dims, NULL) == rank;
  if (space >= 0) H5Sclose(space);
  if (!ok || (expect_rows != (size_t)-1 && dims[0] != expect_rows)) {
    H5Dclose(ds);
    return BREACH_ERROR(r->ctx, BREACH_ERR_INPUT, "%s: dataset '%s' has %llu "
                        "rows, expected %zu", r->path, name,
                        (unsigned long long)dims[0], expect_rows);
  }
  size_t n = (size_t)dims[0] * (size_t)(rank == 2 ? dims[1] : 1);
  double *v = breach_calloc(r->ctx, n ? n : 1, sizeof *v);
  if (!v) {
    H5Dclose(ds);
    return BREACH_ERR_NOMEM;
  }
  ok = n == 0 || H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v) >= 0;
  H5Dclose(ds);
  if (!ok) {
    free(v);
    return h5_fail(r, name);
  }
  *rows = (size_t)dims[0];
  *cols = rank == 2 ? (size_t)dims[1] : 1;
  *out = v;
  return BREACH_OK;
}

/* The triangles of /mesh/topology into the already created mesh. */
static int read_topology(breach_results *r, size_t n_elems)
{
  hid_t ds = H5Dopen2(r->file, "mesh/topology", H5P_DEFAULT);
  if (ds < 0) return h5_fail(r, "/mesh/topology");
  hid_t space = H5Dget_space(ds);
  hsize_t dims[2] = {0, 0};
  bool ok = space >= 0 && H5Sget_simple_extent_ndims(space) == 2 &&
            H5Sget_simple_extent_dims(space, dims, NULL) == 2 &&
            dims[0] == n_elems && dims[1] == 3;
  if (space >= 0) H5Sclose(space);
  bool read = ok && (n_elems == 0 ||
                     H5Dread(ds, H5T_NATIVE_INT32, H5S_ALL, H5S_ALL,
                             H5P_DEFAULT, r->mesh->elem) >= 0);
  H5Dclose(ds);
  BREACH_CHECK(ok, r->ctx, BREACH_ERR_INPUT, "%s: /mesh/topology is not %zu "
               "triangles", r->path, n_elems);
  if (!read) return h5_fail(r, "/mesh/topology");
  size_t n_nodes = (size_t)r->mesh->n_nodes;
  for (size_t e = 0; e < 3 * n_elems; e++)
    BREACH_CHECK(r->mesh->elem[e] >= 0 && (size_t)r->mesh->elem[e] < n_nodes,
                 r->ctx, BREACH_ERR_INPUT, "%s: element %zu names node %d of "
                 "%zu", r->path, e / 3, (int)r->mesh->elem[e], n_nodes);
  return BREACH_OK;
}

static int topology_rows(breach_results *r, size_t *n)
{
  hid_t ds = H5Dopen2(r->file, "mesh/topology", H5P_DEFAULT);
  if (ds < 0) return h5_fail(r, "/mesh/topology");
  hid_t space = H5Dget_space(ds);
  hsize_t dims[2] = {0, 0};
  bool ok = space >= 0 && H5Sget_simple_extent_ndims(space) >= 1 &&
            H5Sget_simple_extent_dims(space, dims, NULL) >= 1;
  if (space >= 0) H5Sclose(space);
  H5Dclose(ds);
  if (!ok) return h5_fail(r, "/mesh/topology");
  *n = (size_t)dims[0];
  return BREACH_OK;
}

static int read_mesh(breach_results *r)
{
  breach_ctx *ctx = r->ctx;
  BREACH_CHECK(H5Lexists(r->file, "mesh", H5P_DEFAULT) > 0, ctx, BREACH_ERR_INPUT,
               "%s has no /mesh group (not a breach run file)", r->path);
  hid_t g = H5Gopen2(r->file, "mesh", H5P_DEFAULT);
  if (g < 0) return h5_fail(r, "/mesh");
  long dim = 0;
  int ok = breach_h5_attr_get_long(g, "dim", &dim);
  H5Gclose(g);
  BREACH_CHECK(ok == 0, ctx, BREACH_ERR_INPUT, "%s: /mesh has no dim attribute",
               r->path);
  r->dim = (int)dim;
  BREACH_CHECK(dim == 2, ctx, BREACH_ERR_INPUT, "%s: the run has a %ldD mesh; "
               "breach plot draws 2D meshes only (open run.xmf in ParaView "
               "for 3D)", r->path, dim);
  double *xyz = NULL;
  size_t n_nodes = 0, cols = 0, n_elems = 0;
  BREACH_CALL(read_doubles(r, r->file, "mesh/coordinates", (size_t)-1, &n_nodes,
                           &cols, &xyz));
  int rc = cols == 3 ? topology_rows(r, &n_elems)
                     : BREACH_ERROR(ctx, BREACH_ERR_INPUT, "%s: "
                                    "/mesh/coordinates is not n x 3", r->path);
  if (!rc) rc = breach_mesh_create(ctx, 2, (breach_idx)n_nodes,
                                   (breach_idx)n_elems, &r->mesh);
  if (!rc) {
    for (size_t i = 0; i < n_nodes; i++) {
      r->mesh->x[2 * i] = xyz[3 * i];
      r->mesh->x[2 * i + 1] = xyz[3 * i + 1];
    }
    rc = read_topology(r, n_elems);
  }
  free(xyz);
  if (!rc) {
    struct breach_mesh_source src = {.name = r->path};
    rc = breach_mesh_finish_source(ctx, r->mesh, &src);
  }
  return rc;
}

static herr_t collect_step(hid_t loc, const char *name, const H5L_info_t *info,
                           void *user)
{
  (void)loc;
  (void)info;
  breach_results *r = user;
  if (strncmp(name, "step_", 5) != 0 || strlen(name) >= sizeof r->groups[0])
    return 0;
  void *p = realloc(r->groups, (r->n_steps + 1) * sizeof r->groups[0]);
  if (!p) return -1;
  r->groups = p;
  snprintf(r->groups[r->n_steps], sizeof r->groups[0], "%s", name);
  r->n_steps++;
  return 0;
}

static int read_steps(breach_results *r)
{
  if (H5Literate(r->file, H5_INDEX_NAME, H5_ITER_INC, NULL, collect_step, r) < 0)
    return h5_fail(r, "the output steps");
  BREACH_CHECK(r->n_steps > 0, r->ctx, BREACH_ERR_INPUT, "%s holds no output "
               "time yet", r->path);
  r->times = breach_calloc(r->ctx, r->n_steps, sizeof *r->times);
  if (!r->times) return BREACH_ERR_NOMEM;
  for (size_t k = 0; k < r->n_steps; k++) {
    hid_t g = H5Gopen2(r->file, r->groups[k], H5P_DEFAULT);
    int rc = g >= 0 ? breach_h5_attr_get_double(g, "time", &r->times[k]) : -1;
    if (g >= 0) H5Gclose(g);
    BREACH_CHECK(rc == 0 && isfinite(r->times[k]), r->ctx, BREACH_ERR_INPUT,
                 "%s: group %s has no time attribute", r->path, r->groups[k]);
  }
  return BREACH_OK;
}

static int open_impl(breach_results *r, const char *dir)
{
  breach_ctx *ctx = r->ctx;
  struct stat st;
  BREACH_CHECK(stat(dir, &st) == 0, ctx, BREACH_ERR_IO, "run directory '%s': %s",
               dir, strerror(errno));
  BREACH_CHECK(S_ISDIR(st.st_mode), ctx, BREACH_ERR_INPUT, "'%s' is not a run "
               "directory", dir);
  size_t len = strlen(dir) + sizeof "/run.h5";
  r->path = breach_calloc(ctx, len, 1);
  if (!r->path) return BREACH_ERR_NOMEM;
  snprintf(r->path, len, "%s/run.h5", dir);
  BREACH_CHECK(stat(r->path, &st) == 0, ctx, BREACH_ERR_IO, "%s: %s (not the "
               "output directory of a run?)", r->path, strerror(errno));
  hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  /* a running breach holds the file's lock: reading must not need it */
  if (fapl >= 0) H5Pset_file_locking(fapl, false, true);
  r->file = H5Fopen(r->path, H5F_ACC_RDONLY, fapl >= 0 ? fapl : H5P_DEFAULT);
  if (fapl >= 0) H5Pclose(fapl);
  if (r->file < 0) {
    char what[256];
    return BREACH_ERROR(ctx, BREACH_ERR_INPUT, "%s: not an HDF5 file (%s)",
                        r->path, breach_h5_what(what, sizeof what));
  }
  BREACH_CALL(read_mesh(r));
  return read_steps(r);
}

int breach_results_open(breach_ctx *ctx, const char *dir, breach_results **out)
{
  *out = NULL;
  breach_results *r = breach_calloc(ctx, 1, sizeof *r);
  if (!r) return BREACH_ERR_NOMEM;
  r->ctx = ctx;
  r->file = H5I_INVALID_HID;
  struct breach_h5_quiet q;
  breach_h5_quiet_begin(&q);
  int rc = open_impl(r, dir);
  breach_h5_quiet_end(&q);
  if (rc) {
    breach_results_destroy(&r);
    return rc;
  }
  *out = r;
  return BREACH_OK;
}

void breach_results_destroy(breach_results **pr)
{
  breach_results *r = *pr;
  if (!r) return;
  if (r->file >= 0) H5Fclose(r->file);
  breach_mesh_destroy(&r->mesh);
  free(r->times);
  free(r->groups);
  free(r->path);
  free(r);
  *pr = NULL;
}

breach_ctx *breach_results_ctx(const breach_results *r) { return r->ctx; }
int breach_results_dim(const breach_results *r) { return r->dim; }
const struct breach_mesh *breach_results_mesh(const breach_results *r)
{
  return r->mesh;
}
size_t breach_results_step_count(const breach_results *r) { return r->n_steps; }
double breach_results_time(const breach_results *r, size_t step)
{
  return r->times[step];
}

int breach_results_find_time(breach_results *r, double t, size_t *step)
{
  double lo = r->times[0], hi = r->times[0], gap = INFINITY;
  size_t best = 0;
  for (size_t k = 0; k < r->n_steps; k++) {
    lo = fmin(lo, r->times[k]);
    hi = fmax(hi, r->times[k]);
    if (fabs(r->times[k] - t) < fabs(r->times[best] - t)) best = k;
    for (size_t j = 0; j < k; j++)
      if (r->times[j] != r->times[k])
        gap = fmin(gap, fabs(r->times[j] - r->times[k]));
  }
  /* with one output time, accept times within rounding of it */
  double tol = isfinite(gap) ? 0.5 * gap : 1e-9 * fmax(1.0, fabs(hi));
  BREACH_CHECK(isfinite(t) && t >= lo - tol && t <= hi + tol, r->ctx,
               BREACH_ERR_INPUT, "--time %g s is outside the run's output "
               "times (%g s to %g s, %zu outputs)", t, lo, hi, r->n_steps);
  *step = best;
  return BREACH_OK;
}

struct name_list {
  char **names;
  size_t n;
  bool failed;
};

static herr_t collect_field(hid_t loc, const char *name, const H5L_info_t *info,
                            void *user)
{
  (void)info;
  struct name_list *l = user;
  H5O_info_t oi;
  if (H5Oget_info_by_name(loc, name, &oi, H5P_DEFAULT) < 0 || oi.type != H5O_TYPE_DATASET)
    return 0;
  char **p = realloc(l->names, (l->n + 1) * sizeof *p);
  char *s = p ? strdup(name) : NULL;
  if (p) l->names = p;
  if (!s) {
    l->failed = true;
    return -1;
  }
  l->names[l->n++] = s;
  return 0;
}

int breach_results_field_names(breach_results *r, size_t step, char ***names,
                               size_t *n)
{
  *names = NULL;
  *n = 0;
  struct name_list l = {0};
  struct breach_h5_quiet q;
  breach_h5_quiet_begin(&q);
  hid_t g = H5Gopen2(r->file, r->groups[step], H5P_DEFAULT);
  herr_t it = g >= 0 ? H5Literate(g, H5_INDEX_NAME, H5_ITER_INC, NULL,
                                  collect_field, &l)
                     : -1;
  if (g >= 0) H5Gclose(g);
  breach_h5_quiet_end(&q);
  if (it < 0) {
    for (size_t i = 0; i < l.n; i++) free(l.names[i]);
    free(l.names);
    if (l.failed) return BREACH_ERROR(r->ctx, BREACH_ERR_NOMEM, "out of memory");
    return BREACH_ERROR(r->ctx, BREACH_ERR_IO, "%s: cannot list the fields of "
                        "%s", r->path, r->groups[step]);
  }
  *names = l.names;
  *n = l.n;
  return BREACH_OK;
}

static void free_names(char **names, size_t n)
{
  for (size_t i = 0; i < n; i++) free(names[i]);
  free(names);
}

static int unknown_field(breach_results *r, size_t step, const char *name)
{
  char **names = NULL;
  size_t n = 0;
  BREACH_CALL(breach_results_field_names(r, step, &names, &n));
  char list[512] = "";
  size_t used = 0;
  for (size_t i = 0; i < n && i < RESULTS_LIST_MAX && used < sizeof list; i++)
    used += (size_t)snprintf(list + used, sizeof list - used, "%s%s",
                             i ? ", " : "", names[i]);
  const char *hint = breach_suggest(name, (const char *const *)names, n);
  int rc = BREACH_ERROR(r->ctx, BREACH_ERR_INPUT, "%s: no field '%s' at t = %g "
                        "s (%s%s%s%s%s)", r->path, name, r->times[step],
                        hint ? "did you mean '" : "", hint ? hint : "",
                        hint ? "'? " : "", n ? "fields: " : "no fields",
                        list);
  free_names(names, n);
  return rc;
}

static void read_unit(hid_t ds, char *unit, size_t size)
{
  unit[0] = '\0';
  if (H5Aexists(ds, "unit") <= 0) return;
  hid_t a = H5Aopen(ds, "unit", H5P_DEFAULT);
  hid_t t = a >= 0 ? H5Aget_type(a) : H5I_INVALID_HID;
  if (t >= 0 && H5Tget_class(t) == H5T_STRING && !H5Tis_variable_str(t)) {
    size_t n = H5Tget_size(t);
    /* a longer unit is not a unit breach wrote: leave it out */
    if (n < size && H5Aread(a, t, unit) >= 0) unit[n] = '\0';
    else unit[0] = '\0';
  }
  if (t >= 0) H5Tclose(t);
  if (a >= 0) H5Aclose(a);
}

static int field_impl(breach_results *r, size_t step, const char *name,
                      struct breach_result_field *f)
{
  char path[RESULTS_NAME_MAX + 40];
  BREACH_CHECK(strlen(name) < RESULTS_NAME_MAX && !strchr(name, '/'), r->ctx,
               BREACH_ERR_INPUT, "'%s' is not a field name", name);
  snprintf(path, sizeof path, "%s/%s", r->groups[step], name);
  H5O_info_t oi;
  if (H5Lexists(r->file, path, H5P_DEFAULT) <= 0 ||
      H5Oget_info_by_name(r->file, path, &oi, H5P_DEFAULT) < 0 ||
      oi.type != H5O_TYPE_DATASET)
    return unknown_field(r, step, name);
  hid_t ds = H5Dopen2(r->file, path, H5P_DEFAULT);
  if (ds < 0) return h5_fail(r, path);
  long loc = -1;
  breach_h5_attr_get_long(ds, "location", &loc);
  read_unit(ds, f->unit, sizeof f->unit);
  H5Dclose(ds);
  BREACH_CHECK(loc == BREACH_LOC_NODE || loc == BREACH_LOC_ELEM, r->ctx,
               BREACH_ERR_INPUT, "%s: '%s' is not a node or element field",
               r->path, name);
  size_t rows = loc == BREACH_LOC_NODE ? (size_t)r->mesh->n_nodes
                                       : (size_t)r->mesh->n_elems;
  size_t got = 0, cols = 0;
  BREACH_CALL(read_doubles(r, r->file, path, rows, &got, &cols, &f->values));
  f->n = rows;
  f->ncomp = (int)cols;
  f->location = (int)loc;
  return BREACH_OK;
}

int breach_results_field(breach_results *r, size_t step, const char *name,
                         struct breach_result_field *f)
{
  memset(f, 0, sizeof *f);
  struct breach_h5_quiet q;
  breach_h5_quiet_begin(&q);
  int rc = field_impl(r, step, name, f);
  breach_h5_quiet_end(&q);
  return rc;
}

int breach_results_particles(breach_results *r, size_t step, double **xyz,
                             size_t *n)
{
  *xyz = NULL;
  *n = 0;
  char path[64];
  snprintf(path, sizeof path, "%s/particles/coordinates", r->groups[step]);
  struct breach_h5_quiet q;
  breach_h5_quiet_begin(&q);
  int rc = BREACH_OK;
  if (breach_h5_exists(r->file, path)) {
    size_t rows = 0, cols = 0;
    double *v = NULL;
    rc = read_doubles(r, r->file, path, (size_t)-1, &rows, &cols, &v);
    if (!rc && cols != 3) {
      free(v);
      rc = BREACH_ERROR(r->ctx, BREACH_ERR_INPUT, "%s: %s is not n x 3", r->path, path);
    } else if (!rc) {
      *n = rows;
      *xyz = v;
    }
  }
  breach_h5_quiet_end(&q);
  return rc;
}

const char *breach_results_unit(breach_results *r, const char *name)
{
  char path[RESULTS_NAME_MAX + 40];
  r->unit[0] = '\0';
  if (strlen(name) >= RESULTS_NAME_MAX) return r->unit;
  snprintf(path, sizeof path, "%s/%s", r->groups[r->n_steps - 1], name);
  struct breach_h5_quiet q;
  breach_h5_quiet_begin(&q);
  char *unit = r->unit;
  unit[0] = '\0';
  if (H5Lexists(r->file, path, H5P_DEFAULT) > 0) {
    hid_t ds = H5Dopen2(r->file, path, H5P_DEFAULT);
    if (ds >= 0) {
      read_unit(ds, unit, sizeof r->unit);
      H5Dclose(ds);
    }
  }
  breach_h5_quiet_end(&q);
  return unit;
}
