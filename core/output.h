/* Output: HDF5 + XDMF fields, probes, series, checkpoints.  Private. */
#ifndef BREACH_CORE_OUTPUT_H
#define BREACH_CORE_OUTPUT_H

#include <breach/plugin.h>

/* Create the output directory (it must not exist, or be empty, unless
 * overwrite) and the HDF5 file with the mesh.  `section` is the scene's
 * `output` map (fields to write, probes) or NULL. */
int breach_output_create(breach_ctx *ctx, const char *dir,
                         const struct breach_mesh *mesh, breach_fields *fields,
                         const breach_snode *section, bool overwrite,
                         breach_output **out);
/* Reopen an existing output directory to append after a restart from time t
 * (drops output times after t). */
int breach_output_reopen(breach_ctx *ctx, const char *dir,
                         const struct breach_mesh *mesh, breach_fields *fields,
                         const breach_snode *section, double t,
                         breach_output **out);
/* Write the requested fields (and particles) at time t; updates the XDMF
 * index so that what was written stays readable. */
int breach_output_write(breach_output *out, double t);
/* Sample probes whose interval has passed (call after each accepted step). */
int breach_output_probe(breach_output *out, double t);
int breach_output_flush(breach_output *out);
void breach_output_destroy(breach_output **out);

/* Checkpoints: one HDF5 file holding every STATE field (all history slots),
 * the particle count and named blobs.  Written to a temporary name and
 * renamed, so a crash never leaves a half checkpoint. */
int breach_checkpoint_create(breach_ctx *ctx, const char *path,
                             breach_checkpoint **cp);
int breach_checkpoint_open(breach_ctx *ctx, const char *path,
                           breach_checkpoint **cp);
/* Prefix for the keys of put/get ("module/water/"). */
void breach_checkpoint_set_prefix(breach_checkpoint *cp, const char *prefix);
int breach_checkpoint_save_fields(breach_checkpoint *cp, breach_fields *f);
int breach_checkpoint_load_fields(breach_checkpoint *cp, breach_fields *f);
/* An in-memory checkpoint named `name` in messages, with `reserve` bytes
 * allocated up front (see checkpoint.c): put, get, save_fields and
 * load_fields work on it as on a file, close frees it.  Clear forgets every
 * entry and keeps the memory, to write it anew. */
int breach_checkpoint_memory_create(breach_ctx *ctx, const char *name,
                                    size_t reserve, breach_checkpoint **cp);
void breach_checkpoint_memory_clear(breach_checkpoint *cp);
/* Its whole content as bytes (borrowed; valid until the next put), to be
 * stored as one entry of a file checkpoint, and back: set_image replaces
 * the content with a copy of such bytes, checking their structure. */
const void *breach_checkpoint_memory_image(const breach_checkpoint *cp,
                                           size_t *bytes);
int breach_checkpoint_memory_set_image(breach_checkpoint *cp, const void *image,
                                       size_t bytes);
/* Finish (rename into place when writing) and free.  After a failed write
 * the temporary file is removed and the earlier error's code returned. */
int breach_checkpoint_close(breach_checkpoint **cp);

/* ------------------------------------------------------------------------ */
/* HDF5 plumbing shared by output.c and checkpoint.c. */

/* HDF5 prints its error stack on every failure unless told not to.  That
 * setting is library state, so each kernel call that uses HDF5 turns the
 * printing off on entry and restores it on exit. */
struct breach_h5_quiet {
  void (*func)(void);
  void *data;
};
void breach_h5_quiet_begin(struct breach_h5_quiet *q);
void breach_h5_quiet_end(const struct breach_h5_quiet *q);
/* The most specific message on HDF5's error stack, e.g. "file signature not
 * found", written into buf (also returned). */
const char *breach_h5_what(char *buf, size_t size);

#ifdef H5_VERS_MAJOR /* for files that include hdf5.h first */
/* Scalar attributes; return a negative value on failure. */
int breach_h5_attr_put_double(hid_t loc, const char *name, double v);
int breach_h5_attr_put_long(hid_t loc, const char *name, long v);
int breach_h5_attr_put_string(hid_t loc, const char *name, const char *v);
int breach_h5_attr_get_double(hid_t loc, const char *name, double *v);
int breach_h5_attr_get_long(hid_t loc, const char *name, long *v);
/* Whether every component of the path "a/b/c" under loc exists. */
bool breach_h5_exists(hid_t loc, const char *path);
#endif

#endif
