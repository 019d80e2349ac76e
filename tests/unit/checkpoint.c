/* Checkpoints: fields and blobs round trip bit for bit, mismatches with the
 * scene, missing and corrupt files. */
#include <hdf5.h>

#include "ctx.h"
#include "fields.h"
#include "output.h"
#include "test.h"

#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

struct layout {
  int vel_ncomp;           /* -1: a vector */
  bool with_pressure;
  bool with_level;
  breach_idx n_nodes;
};

static breach_fields *make_fields(breach_ctx *ctx, struct layout l)
{
  breach_fields *fs = NULL;
  T_OK(ctx, breach_fields_create(ctx, &fs));
  struct breach_field_spec s[] = {
      {"velocity", BREACH_LOC_NODE, l.vel_ncomp, 1, BREACH_FIELD_STATE, "m/s", ""},
      {"pressure", BREACH_LOC_NODE, 1, 0, BREACH_FIELD_STATE, "Pa", ""},
      {"level", BREACH_LOC_NODE, 1, 0, BREACH_FIELD_STATE, "m", ""},
      {"viscosity", BREACH_LOC_ELEM, 1, 0, BREACH_FIELD_WRITE, "Pa s", ""},
      {"particle_position", BREACH_LOC_PARTICLE, -1, 1, BREACH_FIELD_STATE,
       "m", ""},
  };
  for (size_t i = 0; i < sizeof s / sizeof s[0]; i++) {
    if ((i == 1 && !l.with_pressure) || (i == 2 && !l.with_level)) continue;
    T_OK(ctx, breach_fields_declare(fs, &s[i], "test"));
  }
  T_OK(ctx, breach_fields_allocate(fs, l.n_nodes, 3, 2));
  return fs;
}

/* Values whose bits a lossy format would change. */
static double tricky(size_t i)
{
  static const double v[] = {1.0 / 3.0, -0.0, 4.9e-324, 1.7976931348623157e308,
                             -2.0 / 7.0, 0.1, 1e-300};
  return v[i % 7] * (double)(1 + i / 7);
}

static void fill_state(breach_fields *fs)
{
  for (size_t i = 0; i < breach_fields_count(fs); i++) {
    breach_field *f = breach_fields_at(fs, i);
    size_t n = (size_t)breach_field_count(f) * (size_t)breach_field_ncomp(f);
    for (int k = 0; k <= breach_field_history(f); k++)
      for (size_t j = 0; j < n; j++)
        breach_field_data(f, k)[j] = tricky(j + 31 * (size_t)k + 97 * i);
  }
}

static bool same_state(breach_fields *a, breach_fields *b)
{
  if (breach_fields_particle_count(a) != breach_fields_particle_count(b))
    return false;
  for (size_t i = 0; i < breach_fields_count(a); i++) {
    breach_field *f = breach_fields_at(a, i);
    if (!(breach_field_access(f) & BREACH_FIELD_STATE)) continue;
    breach_field *g = breach_fields_find(b, breach_field_name(f));
    size_t n = (size_t)breach_field_count(f) * (size_t)breach_field_ncomp(f);
    for (int k = 0; k <= breach_field_history(f); k++)
      if (memcmp(breach_field_data(f, k), breach_field_data(g, k),
                 n * sizeof(double)))
        return false;
  }
  return true;
}

static bool exists(const char *path)
{
  struct stat st;
  return stat(path, &st) == 0;
}

int main(void)
{
  breach_ctx *ctx = t_ctx();
  const char *dir = t_tmpdir();
  char path[4200], tmp[4300];
  snprintf(path, sizeof path, "%s/cp.h5", dir);
  snprintf(tmp, sizeof tmp, "%s.tmp", path);

  struct layout base = {-1, true, false, 4};
  breach_fields *fs = make_fields(ctx, base);
  T_OK(ctx, breach_fields_resize_particles(fs, 7));
  fill_state(fs);
  unsigned char blob[37];
  for (size_t i = 0; i < sizeof blob; i++) blob[i] = (unsigned char)(i * 53 + 7);

  breach_checkpoint *cp = NULL;
  T_OK(ctx, breach_checkpoint_create(ctx, path, &cp));
  T_CHECK(exists(tmp) && !exists(path)); /* a crash leaves no half file */
  T_OK(ctx, breach_checkpoint_save_fields(cp, fs));
  breach_checkpoint_set_prefix(cp, "module/water/");
  T_OK(ctx, breach_checkpoint_put(cp, "state", blob, sizeof blob));
  T_OK(ctx, breach_checkpoint_put(cp, "empty", NULL, 0));
  breach_checkpoint_set_prefix(cp, "scheduler/");
  T_OK(ctx, breach_checkpoint_put(cp, "state", blob, 5));
  T_OK(ctx, breach_checkpoint_close(&cp));
  T_CHECK(cp == NULL);
  T_CHECK(exists(path) && !exists(tmp));

  /* round trip */
  breach_fields *back = make_fields(ctx, base);
  T_OK(ctx, breach_checkpoint_open(ctx, path, &cp));
  T_OK(ctx, breach_checkpoint_load_fields(cp, back));
  T_CHECK(same_state(fs, back));
  T_CHECK(breach_fields_particle_count(back) == 7);
  unsigned char got[64];
  size_t bytes = sizeof got;
  breach_checkpoint_set_prefix(cp, "module/water/");
  T_OK(ctx, breach_checkpoint_get(cp, "state", got, &bytes));
  T_CHECK(bytes == sizeof blob && memcmp(got, blob, sizeof blob) == 0);
  bytes = sizeof got;
  T_OK(ctx, breach_checkpoint_get(cp, "empty", got, &bytes));
  T_CHECK(bytes == 0);
  bytes = 10;
  T_ERR(ctx, breach_checkpoint_get(cp, "state", got, &bytes), BREACH_ERR_INPUT,
        "entry 'module/water/state' holds 37 bytes, more than the 10 expected");
  T_CHECK(bytes == sizeof blob);
  bytes = sizeof got;
  T_ERR(ctx, breach_checkpoint_get(cp, "nope", got, &bytes), BREACH_ERR_INPUT,
        "has no entry 'module/water/nope'");
  breach_checkpoint_set_prefix(cp, "module/fluid/");
  T_ERR(ctx, breach_checkpoint_get(cp, "state", got, &bytes), BREACH_ERR_INPUT,
        "has no entry 'module/fluid/state'");
  breach_checkpoint_set_prefix(cp, "scheduler/");
  bytes = sizeof got;
  T_OK(ctx, breach_checkpoint_get(cp, "state", got, &bytes));
  T_CHECK(bytes == 5 && memcmp(got, blob, 5) == 0);
  T_ERR(ctx, breach_checkpoint_put(cp, "more", blob, 1), BREACH_ERR_INTERNAL,
        "is open for reading");
  T_ERR(ctx, breach_checkpoint_save_fields(cp, back), BREACH_ERR_INTERNAL,
        "is open for reading");

  /* the scene changed since the checkpoint */
  struct layout l = base;
  l.vel_ncomp = 3;
  breach_fields *other = make_fields(ctx, l);
  T_ERR(ctx, breach_checkpoint_load_fields(cp, other), BREACH_ERR_INPUT,
        "does not match the scene: field 'velocity' has 2 components there, "
        "3 here");
  T_CHECK(breach_fields_particle_count(other) == 0); /* nothing was loaded */
  breach_fields_destroy(&other);
  l = base;
  l.with_level = true;
  other = make_fields(ctx, l);
  T_ERR(ctx, breach_checkpoint_load_fields(cp, other), BREACH_ERR_INPUT,
        "field 'level' is missing there");
  breach_fields_destroy(&other);
  l = base;
  l.with_pressure = false;
  other = make_fields(ctx, l);
  T_ERR(ctx, breach_checkpoint_load_fields(cp, other), BREACH_ERR_INPUT,
        "field 'pressure' is there but not declared here");
  breach_fields_destroy(&other);
  l = base;
  l.n_nodes = 5;
  other = make_fields(ctx, l);
  T_ERR(ctx, breach_checkpoint_load_fields(cp, other), BREACH_ERR_INPUT,
        "field 'velocity' is on 4 nodes there, 5 here");
  breach_fields_destroy(&other);
  T_OK(ctx, breach_checkpoint_close(&cp));

  /* missing, garbage, truncated, foreign */
  char missing[4200];
  snprintf(missing, sizeof missing, "%s/none.h5", dir);
  T_ERR(ctx, breach_checkpoint_open(ctx, missing, &cp), BREACH_ERR_IO,
        "none.h5': No such file or directory");
  T_CHECK(cp == NULL);
  const char *junk = t_write_file(dir, "junk.h5", "this is not HDF5\n");
  T_ERR(ctx, breach_checkpoint_open(ctx, junk, &cp), BREACH_ERR_INPUT,
        "junk.h5' is not an HDF5 file");
  struct stat st;
  T_CHECK(stat(path, &st) == 0);
  T_CHECK(truncate(path, st.st_size / 2) == 0);
  T_ERR(ctx, breach_checkpoint_open(ctx, path, &cp), BREACH_ERR_INPUT,
        "cp.h5");
  char foreign[4200];
  snprintf(foreign, sizeof foreign, "%s/foreign.h5", dir);
  hid_t f = H5Fcreate(foreign, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  T_CHECK(f >= 0);
  H5Fclose(f);
  T_ERR(ctx, breach_checkpoint_open(ctx, foreign, &cp), BREACH_ERR_INPUT,
        "is an HDF5 file but not a breach checkpoint");

  /* a checkpoint that failed half way is not renamed into place */
  char failed[4200];
  snprintf(failed, sizeof failed, "%s/failed.h5", dir);
  T_OK(ctx, breach_checkpoint_create(ctx, failed, &cp));
  T_OK(ctx, breach_checkpoint_put(cp, "state", blob, 1));
  T_ERR(ctx, breach_checkpoint_put(cp, "state", blob, 1), BREACH_ERR_INTERNAL,
        "entry 'state' written twice");
  T_ERR(ctx, breach_checkpoint_put(cp, "", blob, 1), BREACH_ERR_ARG,
        "bad entry name ''");
  T_CHECK(breach_checkpoint_close(&cp) == BREACH_ERR_INTERNAL);
  T_CHECK(!exists(failed));
  breach_error_clear(ctx);
  char nodir[4200];
  snprintf(nodir, sizeof nodir, "%s/no/such/dir/cp.h5", dir);
  T_ERR(ctx, breach_checkpoint_create(ctx, nodir, &cp), BREACH_ERR_IO,
        "cannot create");

  breach_fields_destroy(&fs);
  breach_fields_destroy(&back);
  breach_ctx_destroy(&ctx);
  return t_done("checkpoint");
}
