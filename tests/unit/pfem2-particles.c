/* pfem2 particle stage on hand-built meshes: the seed lattice, seeding by
 * shape, convection along a rigid rotation (order of accuracy), projection
 * of linear fields (exact), reseeding and surplus removal, and the error
 * for a rockfill element left without particles. */
#include "ctx.h"
#include "fields.h"
#include "mesh.h"
#include "test.h"

#include "../../plugins/structure/pfem2.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Unit square (2D) or cube (3D) [lo, hi]^dim with n cells per side, each
 * cell split into 2 triangles or 6 tetrahedra (Kuhn). */
static struct breach_mesh *grid(breach_ctx *ctx, int dim, int n, double lo,
                                double hi)
{
  const int np = n + 1;
  const breach_idx nn = dim == 2 ? np * np : np * np * np;
  const breach_idx ne = dim == 2 ? 2 * n * n : 6 * n * n * n;
  struct breach_mesh *m = NULL;
  if (breach_mesh_create(ctx, dim, nn, ne, &m)) return NULL;
  const double h = (hi - lo) / n;
  for (breach_idx i = 0; i < nn; i++) {
    int ix = i % np, iy = (i / np) % np, iz = i / (np * np);
    m->x[i * dim] = lo + ix * h;
    m->x[i * dim + 1] = lo + iy * h;
    if (dim == 3) m->x[i * dim + 2] = lo + iz * h;
  }
  breach_idx e = 0;
  if (dim == 2) {
    for (int j = 0; j < n; j++)
      for (int i = 0; i < n; i++) {
        breach_idx a = j * np + i, b = a + 1, c = a + np, d = c + 1;
        breach_idx t[2][3] = {{a, b, d}, {a, d, c}};
        for (int k = 0; k < 2; k++, e++) memcpy(m->elem + e * 3, t[k], sizeof t[k]);
      }
  } else {
    static const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2},
                                    {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
    for (int kz = 0; kz < n; kz++)
      for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++)
          for (int q = 0; q < 6; q++, e++) {
            int c[3] = {i, j, kz};
            breach_idx *t = m->elem + e * 4;
            t[0] = (c[2] * np + c[1]) * np + c[0];
            for (int s = 0; s < 3; s++) {
              c[perms[q][s]]++;
              t[s + 1] = (c[2] * np + c[1]) * np + c[0];
            }
          }
  }
  struct breach_mesh_source src = {.reorient = true};
  if (breach_mesh_finish_source(ctx, m, &src)) {
    breach_mesh_destroy(&m);
    return NULL;
  }
  return m;
}

struct rig {
  struct breach_env env;
  struct pfem2 s;
  struct breach_mesh *mesh;
  breach_fields *fields;
};

static int rig_open(breach_ctx *ctx, struct rig *r, int dim, int n, double lo,
                    double hi)
{
  memset(r, 0, sizeof *r);
  r->mesh = grid(ctx, dim, n, lo, hi);
  if (!r->mesh) return BREACH_ERR_INPUT;
  BREACH_CALL(breach_fields_create(ctx, &r->fields));
  const char *names[] = {"particle_position", "particle_velocity",
                         "particle_phase", "particle_displacement",
                         "particle_element"};
  const int ncomp[] = {-1, -1, 1, -1, 1};
  for (int k = 0; k < 5; k++) {
    struct breach_field_spec spec = {.name = names[k], .loc = BREACH_LOC_PARTICLE,
                                     .ncomp = ncomp[k], .access = BREACH_FIELD_WRITE | BREACH_FIELD_STATE,
                                     .unit = "1", .doc = "test"};
    BREACH_CALL(breach_fields_declare(r->fields, &spec, "test"));
  }
  BREACH_CALL(breach_fields_allocate(r->fields, r->mesh->n_nodes,
                                     r->mesh->n_elems, dim));
  r->env = (struct breach_env){.version = BREACH_ENV_VERSION, .ctx = ctx,
                               .name = "pfem2", .mesh = r->mesh,
                               .fields = r->fields};
  struct pfem2 *s = &r->s;
  s->env = &r->env;
  s->ctx = ctx;
  s->mesh = r->mesh;
  s->dim = dim;
  s->nv = dim + 1;
  s->reseed = true;
  s->f_x = breach_fields_find(r->fields, names[0]);
  s->f_v = breach_fields_find(r->fields, names[1]);
  s->f_phase = breach_fields_find(r->fields, names[2]);
  s->f_disp = breach_fields_find(r->fields, names[3]);
  s->f_elem = breach_fields_find(r->fields, names[4]);
  return pfem2_particles_setup(s);
}

static void rig_close(struct rig *r)
{
  pfem2_particles_destroy(&r->s);
  free(r->s.shapes);
  breach_fields_destroy(&r->fields);
  breach_mesh_destroy(&r->mesh);
}

static void test_lattice(void)
{
  double b[20 * 4];
  T_CHECK(pfem2_lattice_build(2, 4, b) == 15);
  T_CHECK(pfem2_lattice_build(3, 3, b) == 20);
  for (int dim = 2; dim <= 3; dim++) {
    int n = pfem2_lattice_build(dim, dim == 2 ? 4 : 3, b);
    for (int i = 0; i < n; i++) {
      double sum = 0, lmin = 1;
      for (int k = 0; k <= dim; k++) {
        sum += b[i * (dim + 1) + k];
        lmin = fmin(lmin, b[i * (dim + 1) + k]);
      }
      T_CLOSE(sum, 1.0, 1e-14);
      T_CHECK(lmin > 0);
      for (int j = 0; j < i; j++) {
        double d = 0;
        for (int k = 0; k <= dim; k++) d += fabs(b[i * (dim + 1) + k] - b[j * (dim + 1) + k]);
        T_CHECK(d > 1e-3);
      }
    }
  }
}

static void test_seed(breach_ctx *ctx)
{
  struct rig r;
  T_OK(ctx, rig_open(ctx, &r, 2, 8, 0.0, 1.0));
  struct pfem2_shape box = {.kind = PFEM2_SHAPE_BOX, .lo = {0, 0}, .hi = {0.5, 1}};
  r.s.shapes = calloc(1, sizeof box);
  r.s.shapes[0] = box;
  r.s.n_shapes = 1;
  T_OK(ctx, pfem2_particles_seed(&r.s));
  T_CHECK(r.s.p.n == 15 * r.mesh->n_elems);
  breach_idx rock = 0;
  for (breach_idx i = 0; i < r.s.p.n; i++) rock += r.s.p.phase[i] < 0;
  printf("  seed: %ld particles in %ld triangles, %ld rockfill\n", (long)r.s.p.n,
         (long)r.mesh->n_elems, (long)rock);
  T_CHECK(rock == 15 * r.mesh->n_elems / 2);
  rig_close(&r);

  T_OK(ctx, rig_open(ctx, &r, 3, 3, 0.0, 1.0));
  T_OK(ctx, pfem2_particles_seed(&r.s));
  T_CHECK(r.s.p.n == 20 * r.mesh->n_elems);
  for (breach_idx i = 0; i < r.s.p.n; i++) {
    double l[4];
    breach_idx e = (breach_idx)r.s.p.elem[i];
    breach_mesh_barycentric(r.mesh, e, r.s.p.x + 3 * i, l);
    T_CHECK(fmin(fmin(l[0], l[1]), fmin(l[2], l[3])) > 0);
  }
  rig_close(&r);
}

/* Largest distance from the start after one revolution of u = (-y, x). */
static double revolution_error(breach_ctx *ctx, struct rig *r, double fraction,
                               const double *u, const double *phase)
{
  T_OK(ctx, pfem2_particles_seed(&r->s));
  const breach_idx n = r->s.p.n;
  double *x0 = malloc((size_t)n * 2 * sizeof *x0);
  memcpy(x0, r->s.p.x, (size_t)n * 2 * sizeof *x0);
  r->s.substep = fraction;
  pfem2_particles_convect(&r->s, u, phase, 2 * M_PI);
  double err = 0;
  for (breach_idx i = 0; i < n; i++) {
    if (hypot(x0[2 * i], x0[2 * i + 1]) > 0.8) continue;
    T_CHECK(r->s.p.elem[i] >= 0);
    double d = hypot(r->s.p.x[2 * i] - x0[2 * i], r->s.p.x[2 * i + 1] - x0[2 * i + 1]);
    err = fmax(err, d);
    /* the element found is the one holding the particle */
    double l[3];
    breach_mesh_barycentric(r->mesh, (breach_idx)r->s.p.elem[i], r->s.p.x + 2 * i, l);
    T_CHECK(fmin(l[0], fmin(l[1], l[2])) > -1e-9);
    /* displacement is accumulated along the way */
    T_CLOSE(r->s.p.disp[2 * i], r->s.p.x[2 * i] - x0[2 * i], 1e-12);
  }
  free(x0);
  return err;
}

static void test_rotation(breach_ctx *ctx)
{
  struct rig r;
  T_OK(ctx, rig_open(ctx, &r, 2, 10, -1.0, 1.0));
  const breach_idx nn = r.mesh->n_nodes;
  double *u = calloc((size_t)nn * 2, sizeof *u), *phase = calloc((size_t)nn, sizeof *phase);
  for (breach_idx i = 0; i < nn; i++) {
    u[2 * i] = -r.mesh->x[2 * i + 1];
    u[2 * i + 1] = r.mesh->x[2 * i];
    phase[i] = 1.0;
  }
  double e1 = revolution_error(ctx, &r, 0.4, u, phase);
  double e2 = revolution_error(ctx, &r, 0.2, u, phase);
  double e3 = revolution_error(ctx, &r, 0.1, u, phase);
  double o1 = log2(e1 / e2), o2 = log2(e2 / e3);
  printf("  rotation: error after one revolution %.3e, %.3e, %.3e (sub-step "
         "0.4, 0.2, 0.1 h): observed order %.2f, %.2f\n", e1, e2, e3, o1, o2);
  T_CHECK(e3 < 0.05); /* a tenth of an element per sub-step, one revolution */
  T_CHECK(o1 > 1.7 && o1 < 2.6);
  T_CHECK(o2 > 1.7 && o2 < 2.6);
  free(u);
  free(phase);
  rig_close(&r);
}

static double linear(int c, const double *x, int dim)
{
  static const double a[4][4] = {{0.2, 0.3, -0.4, 0.1}, {1.0, 2.0, -1.0, 0.5},
                                 {-0.5, 0.3, 0.7, -0.2}, {0.4, -0.6, 0.2, 1.1}};
  double v = a[c][0];
  for (int d = 0; d < dim; d++) v += a[c][1 + d] * x[d];
  return v;
}

static void test_projection(breach_ctx *ctx)
{
  for (int dim = 2; dim <= 3; dim++) {
    struct rig r;
    T_OK(ctx, rig_open(ctx, &r, dim, dim == 2 ? 6 : 3, 0.0, 1.0));
    T_OK(ctx, pfem2_particles_seed(&r.s));
    for (breach_idx i = 0; i < r.s.p.n; i++) {
      const double *x = r.s.p.x + (size_t)i * dim;
      r.s.p.phase[i] = linear(0, x, dim);
      for (int d = 0; d < dim; d++) r.s.p.v[(size_t)i * dim + d] = linear(1 + d, x, dim);
    }
    const breach_idx nn = r.mesh->n_nodes;
    double *phase = calloc((size_t)nn, sizeof *phase);
    pfem2_particles_project(&r.s, r.s.node_vel, phase);
    double err = 0;
    for (breach_idx n = 0; n < nn; n++) {
      const double *x = r.mesh->x + (size_t)n * dim;
      err = fmax(err, fabs(phase[n] - linear(0, x, dim)));
      for (int d = 0; d < dim; d++)
        err = fmax(err, fabs(r.s.node_vel[(size_t)n * dim + d] - linear(1 + d, x, dim)));
    }
    printf("  projection %dD: largest nodal error of a linear field %.2e\n", dim, err);
    T_CHECK(err < 1e-10);
    free(phase);
    rig_close(&r);
  }
}

static breach_idx count_in(const struct pfem2 *s, breach_idx e)
{
  return s->elem_ptr[e + 1] - s->elem_ptr[e];
}

static void test_rebuild(breach_ctx *ctx)
{
  struct rig r;
  T_OK(ctx, rig_open(ctx, &r, 2, 4, 0.0, 1.0));
  T_OK(ctx, pfem2_particles_seed(&r.s));
  const breach_idx nn = r.mesh->n_nodes, n0 = r.s.p.n;
  double *u = calloc((size_t)nn * 2, sizeof *u), *phase = calloc((size_t)nn, sizeof *phase);
  for (breach_idx i = 0; i < nn; i++) phase[i] = -1.0;
  /* element 3 emptied (particles left the mesh), element 1's particles
   * all counted in element 0 (crowded) */
  for (breach_idx i = 0; i < n0; i++) {
    breach_idx e = (breach_idx)r.s.p.elem[i];
    if (e == 3) r.s.p.elem[i] = -1;
    if (e == 1) r.s.p.elem[i] = 0;
  }
  T_OK(ctx, pfem2_particles_rebuild(&r.s, r.s.min_particles,
                                    r.s.refill_particles, u, phase, 0.0));
  printf("  rebuild: element 0 %ld (max %d), 1 %ld and 3 %ld (refilled to %d), "
         "total %ld\n", (long)count_in(&r.s, 0), r.s.max_particles,
         (long)count_in(&r.s, 1), (long)count_in(&r.s, 3), r.s.refill_particles,
         (long)r.s.p.n);
  T_CHECK(count_in(&r.s, 0) == r.s.max_particles);
  T_CHECK(count_in(&r.s, 1) == r.s.refill_particles);
  T_CHECK(count_in(&r.s, 3) == r.s.refill_particles);
  T_CHECK(count_in(&r.s, 2) == 15);
  T_CHECK(r.s.p.n == n0 - 45 + r.s.max_particles + 2 * r.s.refill_particles);
  /* refilled particles sit in their element and take the nodal phase */
  for (breach_idx i = r.s.elem_ptr[3]; i < r.s.elem_ptr[4]; i++) {
    double l[3];
    breach_mesh_barycentric(r.mesh, 3, r.s.p.x + 2 * i, l);
    T_CHECK(fmin(l[0], fmin(l[1], l[2])) > 0);
    T_CHECK(r.s.p.phase[i] == -1.0);
    T_CHECK(r.s.p.elem[i] == 3.0);
  }
  /* without reseeding, an emptied element of rockfill is an error */
  r.s.reseed = false;
  for (breach_idx i = r.s.elem_ptr[5]; i < r.s.elem_ptr[6]; i++) r.s.p.elem[i] = -1;
  T_OK(ctx, pfem2_particles_rebuild(&r.s, r.s.min_particles,
                                    r.s.refill_particles, u, phase, 0.0));
  T_CHECK(count_in(&r.s, 5) == 0);
  T_ERR(ctx, pfem2_particles_check_empty(&r.s, phase, 1.5), BREACH_ERR_SOLVER,
        "pfem2: element 5, centred at (");
  T_ERR(ctx, pfem2_particles_check_empty(&r.s, phase, 1.5), BREACH_ERR_SOLVER,
        "holds no particle at t = 1.5 s");
  free(u);
  free(phase);
  rig_close(&r);
}

int main(void)
{
  breach_ctx *ctx = t_ctx();
  test_lattice();
  test_seed(ctx);
  test_rotation(ctx);
  test_projection(ctx);
  test_rebuild(ctx);
  breach_ctx_destroy(&ctx);
  return t_done("pfem2-particles");
}
