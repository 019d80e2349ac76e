/* Fuzz target for a mesh reader, compiled once per format with
 * FUZZ_MESH_MDPA (Kratos .mdpa) or without (Gmsh .msh): read arbitrary
 * bytes as a mesh
 * (refusing and then flipping inverted elements), and on success locate a
 * few points and compute the quality, so that a mesh the reader accepts is
 * one the rest of the kernel can use.  Any input must end in a clean error
 * or success, never a crash, a leak or a hang. */
#include <stdint.h>

#include "mesh.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void use(const struct breach_mesh *m)
{
  struct breach_mesh_quality q;
  breach_mesh_quality(m, &q);
  double bary[4];
  for (breach_idx i = 0; i < m->n_nodes && i < 8; i++)
    breach_mesh_locate(m, &m->x[(size_t)i * (size_t)m->dim], i % 2 ? 0 : -1, bary);
  breach_mesh_bytes(m);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
  breach_ctx *ctx = NULL;
  if (breach_ctx_create(&ctx) != 0) return 0;
  breach_ctx_set_log_level(ctx, BREACH_LOG_ERROR);
  for (int flip = 0; flip < 2; flip++) {
    struct breach_mesh_options opts = {.reorient = flip};
    struct breach_mesh *m = NULL;
#ifdef FUZZ_MESH_MDPA
    int rc = breach_mesh_parse_mdpa(ctx, "fuzz.mdpa", data, size, &opts, &m);
#else
    int rc = breach_mesh_parse_msh(ctx, "fuzz.msh", data, size, &opts, &m);
#endif
    if (rc == 0) use(m);
    breach_mesh_destroy(&m);
  }
  breach_ctx_destroy(&ctx);
  return 0;
}
