/* Mesh benchmark: a perturbed structured square of about a million
 * triangles, written as a binary Gmsh 4.1 file, then timed: reading,
 * breach_mesh_finish (topology and bins), and point locations with and
 * without a hint.  Prints memory per node and per element.
 *
 *   bench-mesh [cells per side]      (default 708: 1,002,528 triangles) */
#include "ctx.h"
#include "mesh.h"
#include "test.h"

#include <stdlib.h>
#include <string.h>

/* Cells per side of the default square: 2 * 708^2 is just above 1e6. */
#define DEFAULT_CELLS 708
/* Point locations timed per mode. */
#define LOCATIONS 1000000
/* [1] Interior nodes move by up to this fraction of a cell in x and y, so
 * the mesh is unstructured enough that bins and walks do real work. */
#define PERTURBATION 0.25

static void put(FILE *f, const void *p, size_t n) { fwrite(p, 1, n, f); }

static void put_size(FILE *f, uint64_t v) { put(f, &v, sizeof v); }

static void put_int(FILE *f, int32_t v) { put(f, &v, sizeof v); }

static double uniform(unsigned *seed)
{
  return rand_r(seed) / (double)RAND_MAX;
}

/* A binary .msh 4.1 of the unit square cut into n x n cells of two
 * triangles, one physical surface. */
static int write_square(const char *path, int n)
{
  FILE *f = fopen(path, "wb");
  if (!f) return -1;
  const uint64_t np = (uint64_t)(n + 1) * (uint64_t)(n + 1);
  const uint64_t ne = 2 * (uint64_t)n * (uint64_t)n;
  fputs("$MeshFormat\n4.1 1 8\n", f);
  put_int(f, 1);
  fputs("\n$EndMeshFormat\n$PhysicalNames\n1\n2 1 \"domain\"\n$EndPhysicalNames\n"
        "$Entities\n", f);
  put_size(f, 0);
  put_size(f, 0);
  put_size(f, 1);
  put_size(f, 0);
  put_int(f, 1);
  double box[6] = {0, 0, 0, 1, 1, 0};
  put(f, box, sizeof box);
  put_size(f, 1);
  put_int(f, 1);
  put_size(f, 0);
  fputs("\n$EndEntities\n$Nodes\n", f);
  put_size(f, 1);
  put_size(f, np);
  put_size(f, 1);
  put_size(f, np);
  put_int(f, 2);
  put_int(f, 1);
  put_int(f, 0);
  put_size(f, np);
  for (uint64_t i = 1; i <= np; i++) put_size(f, i);
  unsigned seed = 3;
  for (int j = 0; j <= n; j++)
    for (int i = 0; i <= n; i++) {
      double x[3] = {(double)i / n, (double)j / n, 0};
      if (i > 0 && i < n && j > 0 && j < n) {
        x[0] += PERTURBATION / n * (2 * uniform(&seed) - 1);
        x[1] += PERTURBATION / n * (2 * uniform(&seed) - 1);
      }
      put(f, x, sizeof x);
    }
  fputs("\n$EndNodes\n$Elements\n", f);
  put_size(f, 1);
  put_size(f, ne);
  put_size(f, 1);
  put_size(f, ne);
  put_int(f, 2);
  put_int(f, 1);
  put_int(f, 2);
  put_size(f, ne);
  uint64_t tag = 1;
  for (int j = 0; j < n; j++)
    for (int i = 0; i < n; i++) {
      uint64_t a = (uint64_t)j * (uint64_t)(n + 1) + (uint64_t)i + 1;
      uint64_t b = a + 1, c = a + (uint64_t)n + 2, d = a + (uint64_t)n + 1;
      uint64_t t[8] = {tag, a, b, c, tag + 1, a, c, d};
      put(f, t, sizeof t);
      tag += 2;
    }
  fputs("\n$EndElements\n", f);
  return fclose(f) == 0 ? 0 : -1;
}

static double timer_total(breach_ctx *ctx, const char *name)
{
  return breach_timer_total(breach_timer_get(ctx, name));
}

int main(int argc, char **argv)
{
  breach_ctx *ctx = t_ctx();
  int n = argc > 1 ? atoi(argv[1]) : DEFAULT_CELLS;
  if (n < 2) n = DEFAULT_CELLS;
  char path[4200];
  snprintf(path, sizeof path, "%s/square.msh", t_tmpdir());
  double t0 = breach_wtime();
  T_CHECK(write_square(path, n) == 0);
  double t_write = breach_wtime() - t0;

  struct breach_mesh *m = NULL;
  t0 = breach_wtime();
  T_OK(ctx, breach_mesh_load(ctx, path, &m));
  double t_load = breach_wtime() - t0;
  if (!m) return t_done("bench-mesh");
  double t_topo = timer_total(ctx, "mesh/topology");
  double t_bins = timer_total(ctx, "mesh/bins");
  t0 = breach_wtime();
  T_OK(ctx, breach_mesh_finish(ctx, m));
  double t_finish = breach_wtime() - t0;

  double *pts = malloc(2 * LOCATIONS * sizeof *pts);
  unsigned seed = 9;
  for (int k = 0; k < LOCATIONS; k++) {
    pts[2 * k] = uniform(&seed);
    pts[2 * k + 1] = uniform(&seed);
  }
  long found = 0;
  t0 = breach_wtime();
  for (int k = 0; k < LOCATIONS; k++) found += breach_mesh_locate(m, &pts[2 * k], -1, NULL) >= 0;
  double t_bins_only = breach_wtime() - t0;
  T_CHECK(found == LOCATIONS);
  /* a particle path: small steps, the last element as the hint */
  double x[2] = {0.5, 0.5}, step = 0.3 / n;
  breach_idx e = -1;
  found = 0;
  t0 = breach_wtime();
  for (int k = 0; k < LOCATIONS; k++) {
    double dx = step * (2 * uniform(&seed) - 1), dy = step * (2 * uniform(&seed) - 1);
    if (x[0] + dx > 0 && x[0] + dx < 1) x[0] += dx;
    if (x[1] + dy > 0 && x[1] + dy < 1) x[1] += dy;
    e = breach_mesh_locate(m, x, e, NULL);
    found += e >= 0;
  }
  double t_walk = breach_wtime() - t0;
  T_CHECK(found == LOCATIONS);

  size_t bytes = breach_mesh_bytes(m);
  printf("mesh bench: %d nodes, %d triangles, %d boundary faces\n", (int)m->n_nodes,
         (int)m->n_elems, (int)m->n_bfaces);
  printf("  write binary .msh        %8.3f s\n", t_write);
  printf("  load (read + finish)     %8.3f s\n", t_load);
  printf("    parse and build        %8.3f s\n", t_load - t_topo - t_bins);
  printf("    topology               %8.3f s\n", t_topo);
  printf("    bins                   %8.3f s\n", t_bins);
  printf("  breach_mesh_finish again %8.3f s\n", t_finish);
  printf("  %d locations, no hint   %8.3f s (%.0f ns each)\n", LOCATIONS, t_bins_only,
         1e9 * t_bins_only / LOCATIONS);
  printf("  %d locations, walking   %8.3f s (%.0f ns each)\n", LOCATIONS, t_walk,
         1e9 * t_walk / LOCATIONS);
  printf("  memory %.1f MB: %.0f bytes per node, %.0f bytes per element\n",
         bytes / 1e6, (double)bytes / m->n_nodes, (double)bytes / m->n_elems);
  printf("  (bins alone %.1f MB)\n", breach_mesh_bins_bytes(m->bins) / 1e6);
  free(pts);
  breach_mesh_destroy(&m);
  breach_ctx_destroy(&ctx);
  return t_done("bench-mesh");
}
