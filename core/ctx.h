/* Context internals shared across the kernel.  Private. */
#ifndef BREACH_CORE_CTX_H
#define BREACH_CORE_CTX_H

#include <breach/plugin.h>

/* Plugin search directories, in search order. */
size_t breach_ctx_plugin_path_count(const breach_ctx *ctx);
const char *breach_ctx_plugin_path(const breach_ctx *ctx, size_t i);

/* Insert a directory at position pos of the search path (0: searched
 * first); a directory already on the path stays where it is. */
int breach_ctx_insert_plugin_path(breach_ctx *ctx, size_t pos, const char *dir);

/* The context's SUNDIALS context (SUNContext), created on first use;
 * NULL on failure (error recorded). */
void *breach_ctx_sunctx(breach_ctx *ctx);

/* Threads set with breach_ctx_set_threads (0: OpenMP default). */
int breach_ctx_threads(const breach_ctx *ctx);


/* The context's plugin registry slot (created by the registry on first
 * use, freed with the context). */
struct breach_registry;
struct breach_registry **breach_ctx_registry(breach_ctx *ctx);

/* The physics section of the run being set up (NULL: none; laws then get
 * the defaults).  The run owns it and clears it before freeing it. */
struct breach_physics_section;
const struct breach_physics_section *breach_ctx_physics(const breach_ctx *ctx);
void breach_ctx_set_physics(breach_ctx *ctx,
                            const struct breach_physics_section *physics);

/* Write fault injection, for tests (as SQLite's test VFS): every place the
 * kernel writes a file (HDF5 file creation and dataset writes, CSV rows and
 * flushes, the XDMF index, checkpoint files) asks breach_io_fault first;
 * after breach_fault_inject(ctx, BREACH_FAULT_WRITE, n) the n-th such
 * write point of the context fails as if the disk were full (n = 0: none).
 * Write points are counted in every case, so that a test learns their
 * number from a clean run (breach_fault_count). */
enum breach_fault { BREACH_FAULT_WRITE = 1 };
void breach_fault_inject(breach_ctx *ctx, enum breach_fault kind, long n);
long breach_fault_count(const breach_ctx *ctx);
/* Counts a write point; true (errno set to ENOSPC) when it is to fail. */
bool breach_io_fault(breach_ctx *ctx);

#endif
