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
/* Finish (rename into place when writing) and free. */
int breach_checkpoint_close(breach_checkpoint **cp);

#endif
