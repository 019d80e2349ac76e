/* fluid-levelset: the free surface.
 *
 * Wet nodes have phi < 0.  Layer 0 is the wet set; layer k + 1 holds the
 * dry neighbours of layer k, up to `layers`; only the wet nodes and these
 * layers are active.  Velocity and pressure are extrapolated layer by
 * layer, phi is convected with the pore velocity over the same band, and
 * re-distanced every few steps (exact distance to the element's zero plane
 * in cut elements, then an element-wise eikonal update outward). */
#include "fluid.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Correcting sweeps after the outward pass of the re-distancing: two
 * reach the element-wise solution for fronts crossing a layer obliquely. */
#define FLUID_REDIST_SWEEPS 2

/* RK4 stage fractions and weights (as in the momentum step). */
static const double LS_C[3] = {0.5, 0.5, 1.0};
static const double LS_W[4] = {1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0};

void fluid_layers(struct fluid *f, const double *phi)
{
  const struct breach_mesh *m = f->mesh;
  breach_idx nb = 0, nw = 0;
  for (breach_idx i = 0; i < f->n; i++) {
    f->layer[i] = phi[i] < 0 ? 0 : -1;
    if (phi[i] < 0) {
      f->band[nb++] = i;
      f->active[nw++] = i;
    }
  }
  f->n_active = nw;
  breach_idx start = 0;
  for (int k = 1; k <= f->n_layers; k++) {
    breach_idx end = nb;
    for (breach_idx q = start; q < end; q++) {
      breach_idx i = f->band[q];
      for (breach_idx e = m->n2n_ptr[i]; e < m->n2n_ptr[i + 1]; e++) {
        breach_idx j = m->n2n[e];
        if (f->layer[j] >= 0) continue;
        f->layer[j] = k;
        f->band[nb++] = j;
      }
    }
    start = end;
  }
  f->n_band = nb;
}

/* [1] smallest cosine between the surface normal nu and grad N_i, the
 * direction in which node i's velocity changes the volume flux of its
 * wet elements, for which the continuity of those elements sets the
 * node's normal velocity (fluid_extrapolate): below it the normal
 * velocity needed grows like 1/cos and is not determined by them.  Half
 * admits every element shape of an acceptable mesh whose face opposite
 * the node lies along the surface (cos near 1) and excludes the ones
 * where the surface runs through the node's own edges. */
#define FLUID_DIVFREE_MIN_COS 0.5

/* The normal velocity of a first-layer dry node i (velocity u_i already the
 * mean of its wet neighbours) that makes its elements with wet other nodes
 * divergence-free in the least-squares sense: u_i += c nu, nu the mean
 * surface normal grad phi / |grad phi| of those elements, c minimising
 * sum_e |e| (div_e u)^2.  The water's surface then moves as continuity
 * demands: in a film thinner than an element (slip floor below, this node
 * above) the surface sinks at d du/dx where the film accelerates, which
 * the mean velocity (no vertical component) misses (docs/theory-fluid.md,
 * "Thin sheets").  Only nodes without a velocity condition: on a wall the
 * node cannot move along the surface normal, and what continuity would
 * set there is the speed of the contact line along the wall, which the
 * flow behind it carries (the mean extrapolation), not the elements'
 * volume balance. */
static void divergence_free_normal(const struct fluid *f, const double *phi,
                                   double *u, breach_idx i)
{
  const struct breach_mesh *m = f->mesh;
  const int d = f->dim, nv = d + 1;
  double nu[FLUID_MAX_DIM] = {0};
  for (int pass = 0; pass < 2; pass++) {
    double num = 0, den = 0, full = 0;
    for (breach_idx e = m->n2e_ptr[i]; e < m->n2e_ptr[i + 1]; e++) {
      const breach_idx el = m->n2e[e];
      const breach_idx *v = m->elem + (size_t)el * (size_t)nv;
      bool known = true;
      int self = 0;
      for (int k = 0; k < nv; k++) {
        if (v[k] == i) self = k;
        else known = known && f->layer[v[k]] == 0;
      }
      if (!known) continue;
      /* a wet node without a velocity condition carries the surface's
       * normal motion itself: the water is more than a film here */
      for (int k = 0; k < nv; k++)
        if (v[k] != i && f->node_bc[v[k]] == FLUID_NODE_FREE) return;
      double grad[(FLUID_MAX_DIM + 1) * FLUID_MAX_DIM];
      breach_mesh_gradients(m, el, grad);
      const double vol = m->elem_volume[el];
      if (pass == 0) {
        double g[FLUID_MAX_DIM] = {0}, len = 0;
        for (int k = 0; k < nv; k++)
          for (int a = 0; a < d; a++)
            g[a] += phi[v[k]] * grad[(size_t)k * (size_t)d + (size_t)a];
        for (int a = 0; a < d; a++) len += g[a] * g[a];
        len = sqrt(len);
        if (len > 0)
          for (int a = 0; a < d; a++) nu[a] += vol * g[a] / len;
        continue;
      }
      double div = 0, a_n = 0, gg = 0;
      for (int k = 0; k < nv; k++)
        for (int a = 0; a < d; a++)
          div += u[(size_t)v[k] * (size_t)d + (size_t)a] *
                 grad[(size_t)k * (size_t)d + (size_t)a];
      for (int a = 0; a < d; a++) {
        const double gi = grad[(size_t)self * (size_t)d + (size_t)a];
        a_n += nu[a] * gi;
        gg += gi * gi;
      }
      num += vol * div * a_n;
      den += vol * a_n * a_n;
      full += vol * gg;
    }
    if (pass == 0) {
      double len = 0;
      for (int a = 0; a < d; a++) len += nu[a] * nu[a];
      len = sqrt(len);
      if (!(len > 0)) return;
      for (int a = 0; a < d; a++) nu[a] /= len;
      continue;
    }
    if (!(den > FLUID_DIVFREE_MIN_COS * FLUID_DIVFREE_MIN_COS * full)) return;
    const double c = -num / den;
    for (int a = 0; a < d; a++) u[(size_t)i * (size_t)d + (size_t)a] += c * nu[a];
  }
}

void fluid_extrapolate(struct fluid *f, const double *phi, double *u,
                       double *p, double *gp)
{
  const struct breach_mesh *m = f->mesh;
  const int d = f->dim;
  /* dry nodes outside the band carry nothing */
#pragma omp parallel for schedule(static)
  for (breach_idx i = 0; i < f->n; i++) {
    if (f->layer[i] >= 0) continue;
    p[i] = 0;
    for (int a = 0; a < d; a++) {
      u[(size_t)i * (size_t)d + (size_t)a] = 0;
      gp[(size_t)i * (size_t)d + (size_t)a] = 0;
    }
  }
  /* band order is layer order: each node reads lower layers only */
  for (breach_idx q = f->n_active; q < f->n_band; q++) {
    breach_idx i = f->band[q];
    const int k = f->layer[i];
    double su[FLUID_MAX_DIM] = {0}, sg[FLUID_MAX_DIM] = {0}, sp = 0;
    int cnt = 0;
    const double *xi = m->x + (size_t)i * (size_t)d;
    for (breach_idx e = m->n2n_ptr[i]; e < m->n2n_ptr[i + 1]; e++) {
      breach_idx j = m->n2n[e];
      if (f->layer[j] < 0 || f->layer[j] >= k) continue;
      const double *xj = m->x + (size_t)j * (size_t)d;
      double pj = p[j];
      for (int a = 0; a < d; a++) {
        su[a] += u[(size_t)j * (size_t)d + (size_t)a];
        sg[a] += gp[(size_t)j * (size_t)d + (size_t)a];
        pj += gp[(size_t)j * (size_t)d + (size_t)a] * (xi[a] - xj[a]);
      }
      sp += pj;
      cnt++;
    }
    p[i] = sp / cnt;
    for (int a = 0; a < d; a++) {
      u[(size_t)i * (size_t)d + (size_t)a] = su[a] / cnt;
      gp[(size_t)i * (size_t)d + (size_t)a] = sg[a] / cnt;
    }
    if (k == 1 && f->thin_film && f->node_bc[i] == FLUID_NODE_FREE)
      divergence_free_normal(f, phi, u, i);
  }
}

/* Right-hand side of phi_t + a . grad phi = 0 (a = u/n) with the OSS term
 * of the momentum equation, on the band. */
static void ls_rhs(struct fluid *f, const double *phi, double *r)
{
  const struct breach_mesh *m = f->mesh;
  const double *ag = f->ls_edge, *agt = ag + f->e.nnz, *ala = agt + f->e.nnz;
#pragma omp parallel for schedule(static)
  for (breach_idx q = 0; q < f->n_band; q++) {
    breach_idx i = f->band[q];
    double conv = 0, stab = 0;
    for (breach_idx k = m->n2n_ptr[i]; k < m->n2n_ptr[i + 1]; k++) {
      breach_idx j = m->n2n[k];
      double dphi = phi[j] - phi[i];
      conv += ag[k] * dphi;
      stab += ala[k] * dphi - agt[k] * f->lsproj[j];
    }
    r[i] = (-conv - f->lstau[i] * stab) / f->e.mass[i];
  }
}

void fluid_levelset_convect(struct fluid *f, const double *u,
                            const double *phi0, double *phi, double dt)
{
  const struct breach_mesh *m = f->mesh;
  const int d = f->dim;
  const double *por = breach_field_data(f->f_n, 0);
  double *eag = f->ls_edge, *eagt = eag + f->e.nnz, *eala = eagt + f->e.nnz;
  /* tau, the projection a . grad phi at the start of the step and the
   * edge coefficients of ls_rhs, a . g_ij, a . g_ji and a . L_ij a, which
   * the four stages share (a is the pore velocity of u) */
#pragma omp parallel for schedule(static)
  for (breach_idx q = 0; q < f->n_band; q++) {
    breach_idx i = f->band[q];
    double ai[FLUID_MAX_DIM], s = 0;
    for (int a = 0; a < d; a++) {
      ai[a] = u[(size_t)i * (size_t)d + (size_t)a] / por[i];
      s += ai[a] * ai[a];
    }
    double proj = 0;
    for (breach_idx k = m->n2n_ptr[i]; k < m->n2n_ptr[i + 1]; k++) {
      double ag, agt, ala;
      fluid_edge_coefficients(f, d, k, ai, &ag, &agt, &ala);
      eag[k] = ag;
      eagt[k] = agt;
      eala[k] = ala;
      proj += ag * (phi0[m->n2n[k]] - phi0[i]);
    }
    f->lsproj[i] = proj / f->e.mass[i];
    double h = f->e.havg[i];
    f->lstau[i] = 1.0 / (2.0 * sqrt(s) / h + f->stab_conv / dt);
  }
  memcpy(f->phik, phi0, (size_t)f->n * sizeof *f->phik);
  memcpy(phi, phi0, (size_t)f->n * sizeof *phi);
  for (int s = 0; s < 4; s++) {
    ls_rhs(f, f->phik, f->phir);
#pragma omp parallel for schedule(static)
    for (breach_idx q = 0; q < f->n_band; q++) {
      breach_idx i = f->band[q];
      phi[i] += dt * LS_W[s] * f->phir[i];
      if (s < 3) f->phik[i] = phi0[i] + LS_C[s] * dt * f->phir[i];
    }
  }
}

/* [m] distance at x_i from the known values dk at the m points xk (m <= 3)
 * spanning a sub-simplex with x_i, such that the linear interpolant has
 * |grad d| = 1 within it: with E = [x_k - x_i], Q = (E^T E)^-1 and
 * delta = dk - d 1, delta^T Q delta = 1.  The larger root when it is
 * causal (not below the known values) and upwind (the front comes from
 * within the sub-simplex), else +inf. */
FLUID_INLINE double eikonal_subsimplex(const int dim, const double *xi,
                                       const double *xk, const double *dk,
                                       int m)
{
  double G[3][3], Q[3][3];
  for (int a = 0; a < m; a++)
    for (int b = 0; b < m; b++) {
      double s = 0;
      for (int c = 0; c < dim; c++)
        s += (xk[a * dim + c] - xi[c]) * (xk[b * dim + c] - xi[c]);
      G[a][b] = s;
    }
  double det;
  if (m == 1) {
    det = G[0][0];
    Q[0][0] = 1 / det;
  } else if (m == 2) {
    det = G[0][0] * G[1][1] - G[0][1] * G[1][0];
    Q[0][0] = G[1][1] / det;
    Q[1][1] = G[0][0] / det;
    Q[0][1] = Q[1][0] = -G[0][1] / det;
  } else {
    det = G[0][0] * (G[1][1] * G[2][2] - G[1][2] * G[2][1]) -
          G[0][1] * (G[1][0] * G[2][2] - G[1][2] * G[2][0]) +
          G[0][2] * (G[1][0] * G[2][1] - G[1][1] * G[2][0]);
    for (int r = 0; r < 3; r++)
      for (int c = 0; c < 3; c++) {
        int r1 = (c + 1) % 3, r2 = (c + 2) % 3, c1 = (r + 1) % 3,
            c2 = (r + 2) % 3;
        Q[r][c] = (G[r1][c1] * G[r2][c2] - G[r1][c2] * G[r2][c1]) / det;
      }
  }
  if (!(det > 0)) return INFINITY;
  double qa = 0, qb = 0, qc = -1, dmax = -INFINITY;
  for (int a = 0; a < m; a++) {
    dmax = fmax(dmax, dk[a]);
    for (int b = 0; b < m; b++) {
      qa += Q[a][b];
      qb -= 2 * Q[a][b] * dk[b];
      qc += dk[a] * Q[a][b] * dk[b];
    }
  }
  double disc = qb * qb - 4 * qa * qc;
  if (disc < 0 || qa <= 0) return INFINITY;
  double root = (-qb + sqrt(disc)) / (2 * qa);
  if (root < dmax) return INFINITY;
  /* upwind: the front must reach x_i from inside the sub-simplex, i.e.
   * -grad d = -E Q delta is a non-negative combination of the edges */
  for (int a = 0; a < m; a++) {
    double mu = 0;
    for (int b = 0; b < m; b++) mu += Q[a][b] * (dk[b] - root);
    if (mu > 0) return INFINITY;
  }
  return root;
}

/* [m] eikonal update of node i from the known nodes of element el; +inf
 * when no node of el is known.  The smallest causal solution of
 * |grad d| = 1 over the sub-simplices of the element that join i to its
 * known nodes (all of them, then pairs, then single edges), so that a
 * front reaching the element obliquely, where the full solution has a
 * negative discriminant, still gives a value. */
FLUID_INLINE double eikonal_d(const struct fluid *f, breach_idx el,
                              breach_idx i, const double *dist,
                              const unsigned char *known, const int d)
{
  const struct breach_mesh *m = f->mesh;
  const int nv = d + 1;
  const breach_idx *v = m->elem + (size_t)el * (size_t)nv;
  double xk[FLUID_MAX_DIM * FLUID_MAX_DIM], dk[FLUID_MAX_DIM];
  int nk = 0;
  for (int k = 0; k < nv; k++) {
    if (v[k] == i || !known[v[k]]) continue;
    for (int a = 0; a < d; a++) xk[nk * d + a] = m->x[(size_t)v[k] * (size_t)d + (size_t)a];
    dk[nk++] = dist[v[k]];
  }
  const double *xi = m->x + (size_t)i * (size_t)d;
  double best = INFINITY;
  /* every non-empty subset of the known nodes, as a bit mask */
  for (unsigned mask = 1; mask < (1u << nk); mask++) {
    double sx[FLUID_MAX_DIM * FLUID_MAX_DIM], sd[FLUID_MAX_DIM];
    int ms = 0;
    for (int k = 0; k < nk; k++) {
      if (!(mask & (1u << k))) continue;
      for (int a = 0; a < d; a++) sx[ms * d + a] = xk[k * d + a];
      sd[ms++] = dk[k];
    }
    best = fmin(best, eikonal_subsimplex(d, xi, sx, sd, ms));
  }
  return best;
}

/* eikonal_d with the dimension as a constant (its loops unroll). */
static double eikonal(const struct fluid *f, breach_idx el, breach_idx i,
                      const double *dist, const unsigned char *known)
{
  return f->dim == 2 ? eikonal_d(f, el, i, dist, known, 2)
                     : eikonal_d(f, el, i, dist, known, 3);
}

void fluid_redistance(struct fluid *f, double *phi)
{
  const struct breach_mesh *m = f->mesh;
  const int d = f->dim, nv = d + 1;
  unsigned char *known = f->known;
  double *dist = f->dist;
  for (breach_idx i = 0; i < f->n; i++) {
    known[i] = 0;
    dist[i] = INFINITY;
  }
  /* nodes of cut elements: distance to the element's zero plane */
  for (breach_idx el = 0; el < m->n_elems; el++) {
    const breach_idx *v = m->elem + (size_t)el * (size_t)nv;
    bool neg = false, pos = false;
    for (int k = 0; k < nv; k++) {
      if (phi[v[k]] < 0) neg = true;
      else pos = true;
    }
    if (!neg || !pos) continue;
    double grad[(FLUID_MAX_DIM + 1) * FLUID_MAX_DIM], g[FLUID_MAX_DIM] = {0};
    breach_mesh_gradients(m, el, grad);
    for (int k = 0; k < nv; k++)
      for (int a = 0; a < d; a++) g[a] += phi[v[k]] * grad[(size_t)k * (size_t)d + (size_t)a];
    double gn = 0;
    for (int a = 0; a < d; a++) gn += g[a] * g[a];
    gn = sqrt(gn);
    if (gn <= 0) continue;
    for (int k = 0; k < nv; k++) {
      dist[v[k]] = fmin(dist[v[k]], fabs(phi[v[k]]) / gn);
      known[v[k]] = 1;
    }
  }
  /* outward, one graph layer at a time; each node gathers from its
   * elements, so a layer is parallel and independent of thread count */
  breach_idx nq = 0;
  for (breach_idx i = 0; i < f->n; i++)
    if (known[i]) {
      f->queue[nq++] = i;
      f->set_time[i] = 0;
    }
  if (nq == 0) return;
  const breach_idx seeds = nq;
  breach_idx start = 0;
  long layer = 0;
  /* a narrow band: the module reads phi's values in the n_layers graph
   * layers beyond the surface only, and between two re-distancings the
   * surface moves by at most cfl_reject elements per step (a longer step
   * is rejected), so the layers up to n_layers + cfl_reject
   * redistance_every (rounded up) + 1 from it are solved; the re-distancing
   * costs the band, not the mesh */
  const long band = f->n_layers +
                    (long)ceil(f->cfl_reject * f->redistance_every) + 1;
  while (start < nq && layer < band) {
    layer++;
    breach_idx end = nq;
    breach_idx first = nq;
    for (breach_idx q = start; q < end; q++) {
      breach_idx i = f->queue[q];
      for (breach_idx e = m->n2n_ptr[i]; e < m->n2n_ptr[i + 1]; e++) {
        breach_idx j = m->n2n[e];
        if (known[j] || f->mark[j]) continue;
        f->mark[j] = 1;
        f->queue[nq++] = j;
      }
    }
#pragma omp parallel for schedule(static)
    for (breach_idx q = first; q < nq; q++) {
      breach_idx i = f->queue[q];
      double best = INFINITY;
      for (breach_idx e = m->n2e_ptr[i]; e < m->n2e_ptr[i + 1]; e++)
        best = fmin(best, eikonal(f, m->n2e[e], i, dist, known));
      dist[i] = best;
      f->set_time[i] = f->eval_time[i] = layer;
    }
    for (breach_idx q = first; q < nq; q++) {
      known[f->queue[q]] = 1;
      f->mark[f->queue[q]] = 0;
    }
    start = end;
  }
  /* A node reached in graph layer k may lie in elements whose other nodes
   * are in layer k too; its first value came from fewer known nodes and
   * can be too large.  Sweeps in layer order with every node known let
   * such values fall to the element-wise solution (values only decrease).
   * An element whose other nodes have not changed since the node was last
   * evaluated gives the value already taken, so only elements with a node
   * set at or after that evaluation are solved again (set_time and
   * eval_time: the layer number in the outward pass, then one tick per
   * evaluation); the result is that of solving every element. */
  long clock = layer;
  for (int sweep = 0; sweep < FLUID_REDIST_SWEEPS; sweep++)
    for (breach_idx q = seeds; q < nq; q++) {
      breach_idx i = f->queue[q];
      const long seen = f->eval_time[i];
      f->eval_time[i] = ++clock;
      for (breach_idx e = m->n2e_ptr[i]; e < m->n2e_ptr[i + 1]; e++) {
        const breach_idx el = m->n2e[e];
        const breach_idx *v = m->elem + (size_t)el * (size_t)nv;
        bool fresh = false;
        for (int k = 0; k < nv; k++)
          fresh = fresh || (v[k] != i && f->set_time[v[k]] >= seen);
        if (!fresh) continue;
        const double di = eikonal(f, el, i, dist, known);
        if (di < dist[i]) {
          dist[i] = di;
          f->set_time[i] = clock;
        }
      }
    }
  /* beyond the band: the band's largest distance, with phi's sign, as in
   * narrow-band level sets; convection alone would let the values drift
   * where nothing upwind carries them (an inlet without a level) */
  double far = 0;
  for (breach_idx q = 0; q < nq; q++) far = fmax(far, dist[f->queue[q]]);
  for (breach_idx i = 0; i < f->n; i++) {
    const double di = isfinite(dist[i]) ? dist[i] : far;
    phi[i] = phi[i] < 0 ? -di : di;
  }
}

/* Fraction of a simplex where the linear function with vertex values v
 * (nv of them) is negative: the divided difference of (-t)_+^d over the
 * values, with equal values separated by a tiny relative amount. */
static double negative_fraction(const double *v, int nv)
{
  double s[FLUID_MAX_DIM + 2];
  int neg = 0;
  for (int k = 0; k < nv; k++) {
    s[k] = v[k];
    neg += v[k] < 0;
  }
  if (neg == 0) return 0;
  if (neg == nv) return 1;
  for (int a = 1; a < nv; a++)
    for (int b = a; b > 0 && s[b] < s[b - 1]; b--) {
      double t = s[b];
      s[b] = s[b - 1];
      s[b - 1] = t;
    }
  /* [1] relative separation of equal vertex values: far below any volume
   * error that matters, far above round-off in the sum below */
  const double sep = 1e-7 * (s[nv - 1] - s[0]);
  for (int k = 1; k < nv; k++)
    if (s[k] - s[k - 1] < sep) s[k] = s[k - 1] + sep;
  const int d = nv - 1;
  double frac = 0;
  for (int i = 0; i < nv; i++) {
    if (s[i] >= 0) continue;
    double num = pow(-s[i], d), den = 1;
    for (int k = 0; k < nv; k++)
      if (k != i) den *= s[k] - s[i];
    frac += num / den;
  }
  return fmin(1, fmax(0, frac));
}

double fluid_negative_fraction(const double *v, int nv)
{
  return negative_fraction(v, nv);
}

/* By Hermite-Genocchi the divided difference over the vertex values with
 * v[i] repeated is the integral over the simplex weighted by the
 * barycentric coordinate of vertex i: the fraction one dimension up, with
 * vertex i doubled, is (d + 1) times the moment. */
double fluid_negative_moment(const double *v, int nv, int i)
{
  double w[FLUID_MAX_DIM + 2];
  for (int k = 0; k < nv; k++) w[k] = v[k];
  w[nv] = v[i];
  return negative_fraction(w, nv + 1) / nv;
}

/* [m^d] pore water volume of element el (the fraction without a sign
 * change is 0 or 1, as negative_fraction's). */
static double element_water(const struct fluid *f, const double *por,
                            const double *phi, breach_idx el)
{
  const struct breach_mesh *m = f->mesh;
  const int nv = f->dim + 1;
  const breach_idx *v = m->elem + (size_t)el * (size_t)nv;
  double val[FLUID_MAX_DIM + 1], nbar = 0;
  int neg = 0;
  for (int k = 0; k < nv; k++) {
    val[k] = phi[v[k]];
    neg += val[k] < 0;
  }
  if (neg == 0) return 0.0;
  for (int k = 0; k < nv; k++) nbar += por[v[k]] / nv;
  return nbar * m->elem_volume[el] *
         (neg == nv ? 1.0 : negative_fraction(val, nv));
}

double fluid_water_volume(const struct fluid *f, const double *phi)
{
  const double *por = breach_field_data(f->f_n, 0);
  double vol = 0;
  for (breach_idx el = 0; el < f->mesh->n_elems; el++)
    vol += element_water(f, por, phi, el);
  return vol;
}

/* [m] signed distance to the box [lo, hi] (negative inside). */
static double box_distance(const double *x, const double *lo, const double *hi,
                           int d)
{
  double out = 0, in = -INFINITY;
  for (int a = 0; a < d; a++) {
    double q = fmax(lo[a] - x[a], x[a] - hi[a]);
    if (q > 0) out += q * q;
    in = fmax(in, q);
  }
  return sqrt(out) + fmin(in, 0);
}

/* A warning for an initial water box whose face lies on a face of the
 * mesh's bounding box (a wall): the nodes there are at distance 0, on the
 * surface, and start dry, so the water starts short of the wall by up to
 * an element.  The run can go on; a box that reaches beyond the wall
 * fills it. */
static void flush_warning(struct fluid *f, const breach_snode *b, size_t k,
                          const double *bl, const double *bh,
                          const double *lo, const double *hi, double diag)
{
  /* [1] relative coincidence of a box face and a mesh face: round-off of
   * coordinates written in a scene next to the mesh's size */
  const double same = 1e-9;
  static const char axes[] = "xyz";
  for (int a = 0; a < f->dim; a++) {
    double at = NAN;
    if (fabs(bl[a] - lo[a]) <= same * diag) at = lo[a];
    else if (fabs(bh[a] - hi[a]) <= same * diag) at = hi[a];
    if (isnan(at)) continue;
    breach_log(f->ctx, BREACH_LOG_WARN, f->name, "%s: initial water box %zu "
               "ends at %c = %g m, on the mesh's boundary: the nodes there lie "
               "on the surface and start dry; let the box reach beyond the "
               "wall to fill it", breach_snode_where(b), k, axes[a], at);
    return;
  }
}

int fluid_initial_read(struct fluid *f, const breach_snode *node)
{
  const struct breach_mesh *m = f->mesh;
  const int d = f->dim;
  double *phi = breach_field_data(f->f_phi, 0);
  double *p = breach_field_data(f->f_p, 0);
  const double g = fabs(f->g[d - 1]);
  double lo[FLUID_MAX_DIM], hi[FLUID_MAX_DIM];
  for (int a = 0; a < d; a++) {
    lo[a] = INFINITY;
    hi[a] = -INFINITY;
  }
  for (breach_idx i = 0; i < f->n; i++)
    for (int a = 0; a < d; a++) {
      lo[a] = fmin(lo[a], m->x[(size_t)i * (size_t)d + (size_t)a]);
      hi[a] = fmax(hi[a], m->x[(size_t)i * (size_t)d + (size_t)a]);
    }
  double diag = 0;
  for (int a = 0; a < d; a++) diag += (hi[a] - lo[a]) * (hi[a] - lo[a]);
  diag = sqrt(diag);
  const breach_snode *level = breach_snode_get(node, "level");
  const breach_snode *boxes = breach_snode_get(node, "boxes");
  f->free_surface = level || boxes;
  if (!f->free_surface) {
    /* no free surface: the whole mesh is water */
    for (breach_idx i = 0; i < f->n; i++) phi[i] = -diag;
    return BREACH_OK;
  }
  for (breach_idx i = 0; i < f->n; i++) {
    phi[i] = INFINITY;
    p[i] = 0;
  }
  if (level) {
    double z;
    BREACH_CALL(breach_snode_double(f->ctx, level, "m", &z));
    BREACH_CHECK(z > lo[d - 1], f->ctx, BREACH_ERR_INPUT, "%s: %s: initial "
                 "water level %g m is not above the lowest point of the mesh "
                 "(%g m): no water would lie in the mesh",
                 breach_snode_where(level), f->name, z, lo[d - 1]);
    for (breach_idx i = 0; i < f->n; i++) {
      double y = m->x[(size_t)i * (size_t)d + (size_t)(d - 1)];
      phi[i] = y - z;
      p[i] = fmax(p[i], f->rho * g * (z - y));
    }
  }
  if (boxes) {
    BREACH_CHECK(breach_snode_kind(boxes) == BREACH_SNODE_SEQ, f->ctx,
                 BREACH_ERR_INPUT, "%s: %s: initial boxes must be a list of "
                 "{min, max}", breach_snode_where(boxes), f->name);
    for (size_t k = 0; k < breach_snode_size(boxes); k++) {
      const breach_snode *b = breach_snode_at(boxes, k);
      const breach_snode *bmin = breach_snode_get(b, "min");
      const breach_snode *bmax = breach_snode_get(b, "max");
      BREACH_CHECK(bmin && bmax, f->ctx, BREACH_ERR_INPUT, "%s: %s: an "
                   "initial box needs min and max", breach_snode_where(b),
                   f->name);
      double bl[FLUID_MAX_DIM], bh[FLUID_MAX_DIM], c[FLUID_MAX_DIM];
      breach_idx inside = 0;
      size_t nl = 0, nh = 0;
      BREACH_CALL(breach_snode_doubles(f->ctx, bmin, "m", bl, (size_t)d, &nl));
      BREACH_CALL(breach_snode_doubles(f->ctx, bmax, "m", bh, (size_t)d, &nh));
      BREACH_CHECK(nl == (size_t)d && nh == (size_t)d, f->ctx,
                   BREACH_ERR_INPUT, "%s: %s: box corners need %d coordinates",
                   breach_snode_where(b), f->name, d);
      for (int a = 0; a < d; a++) {
        BREACH_CHECK(bh[a] > bl[a], f->ctx, BREACH_ERR_INPUT, "%s: %s: box "
                     "max must exceed min in every coordinate",
                     breach_snode_where(b), f->name);
        c[a] = 0.5 * (bl[a] + bh[a]);
      }
      for (breach_idx i = 0; i < f->n; i++) {
        const double *x = m->x + (size_t)i * (size_t)d;
        double s = box_distance(x, bl, bh, d);
        phi[i] = fmin(phi[i], s);
        if (s <= 0) p[i] = fmax(p[i], f->rho * g * (bh[d - 1] - x[d - 1]));
        inside += s < 0;
      }
      char centre[BREACH_POINT_TEXT_BYTES];
      BREACH_CHECK(inside > 0, f->ctx, BREACH_ERR_INPUT, "%s: %s: initial "
                   "water box %zu, centre %s, holds no node of the mesh: it "
                   "lies outside the mesh or is smaller than an element",
                   breach_snode_where(b), f->name, k,
                   breach_format_point(centre, sizeof centre, c, d));
      flush_warning(f, b, k, bl, bh, lo, hi, diag);
    }
  }
  return BREACH_OK;
}

/* [m^d] pore water volume of phi from the per-element volumes f->vol_el,
 * refreshed on the elements cut[0..nc) only; summed in element order as
 * fluid_water_volume, so that both give the same bits. */
static double split_water(struct fluid *f, const double *por,
                          const double *phi, breach_idx nc)
{
  for (breach_idx q = 0; q < nc; q++)
    f->vol_el[f->cut_elems[q]] = element_water(f, por, phi, f->cut_elems[q]);
  double vol = 0;
  for (breach_idx el = 0; el < f->mesh->n_elems; el++) vol += f->vol_el[el];
  return vol;
}

/* [1] the volume correction moves phi by at most this fraction of the
 * smallest element height per step, in its local step and in its closing
 * shift alike: it only undoes one step's transport error, a small
 * fraction of the element the surface crosses */
#define VC_MAX_SHIFT 0.1

/* [m^d] water element el would hold with its phi values val shifted by
 * c (element_water on given values). */
static double shifted_water(const struct fluid *f, const double *por,
                            breach_idx el, const double *val, double c)
{
  const struct breach_mesh *m = f->mesh;
  const int nv = f->dim + 1;
  const breach_idx *v = m->elem + (size_t)el * (size_t)nv;
  double s[FLUID_MAX_DIM + 1], nbar = 0;
  for (int k = 0; k < nv; k++) {
    s[k] = val[k] + c;
    nbar += por[v[k]] / nv;
  }
  return nbar * m->elem_volume[el] * negative_fraction(s, nv);
}

/* [m^d] water carried into element el through its faces over dt by u,
 * on the wet part of each face at the mean of phi_old and phi: face k
 * (opposite vertex k) has the outward area vector -d |e| grad N_k. */
static double face_inflow(const struct fluid *f, breach_idx el,
                          const double *u, const double *phi_old,
                          const double *phi, double dt)
{
  const struct breach_mesh *m = f->mesh;
  const int d = f->dim, nv = d + 1;
  const breach_idx *v = m->elem + (size_t)el * (size_t)nv;
  double grad[(FLUID_MAX_DIM + 1) * FLUID_MAX_DIM];
  breach_mesh_gradients(m, el, grad);
  double in = 0;
  for (int k = 0; k < nv; k++) {
    breach_idx fv[FLUID_MAX_DIM];
    int nf = 0;
    for (int c = 0; c < nv; c++)
      if (c != k) fv[nf++] = v[c];
    /* int_F N_e chi for the face's nodes e, the mean of both times */
    double share[FLUID_MAX_DIM] = {0};
    for (int t = 0; t < 2; t++) {
      const double *ph = t ? phi : phi_old;
      double pf[FLUID_MAX_DIM], w[FLUID_MAX_DIM * FLUID_MAX_DIM];
      for (int c = 0; c < d; c++) pf[c] = ph[fv[c]];
      fluid_face_water_mass(d, pf, w);
      for (int c = 0; c < d; c++)
        for (int e = 0; e < d; e++) share[e] += 0.5 * w[c * d + e];
    }
    /* int_F chi u.n = sum_e (u_e . A) int_F N_e chi / |F|, A = |F| n */
    for (int e = 0; e < d; e++) {
      double un = 0;
      for (int a = 0; a < d; a++)
        un += u[(size_t)fv[e] * (size_t)d + (size_t)a] *
              -(double)d * m->elem_volume[el] * grad[(size_t)k * (size_t)d + (size_t)a];
      in -= un * share[e];
    }
  }
  return in * dt;
}

void fluid_volume_local(struct fluid *f, const double *u,
                        const double *phi_old, double *phi, double dt)
{
  const struct breach_mesh *m = f->mesh;
  const int nv = f->dim + 1;
  const double *por = breach_field_data(f->f_n, 0);
  /* [1] the shift of one node's phi that measures the rate of the
   * element's volume with it, as a fraction of the element's height: a
   * secant over a thousandth of the element, so that a surface through a
   * vertex (where the volume is not differentiable) still has a rate */
  const double probe = 1e-3;
  /* [1] an element's gain below this fraction of its volume is the
   * round-off of the volume sums (1e4 machine epsilons), not an error */
  const double noise = 1e-12;
  double *num = f->vc_err, *den = f->vc_sens;
  breach_idx nn = 0;
  for (breach_idx el = 0; el < m->n_elems; el++) {
    const breach_idx *v = m->elem + (size_t)el * (size_t)nv;
    double val[FLUID_MAX_DIM + 1];
    bool neg_old = false, pos_old = false, neg = false, pos = false;
    for (int k = 0; k < nv; k++) {
      val[k] = phi[v[k]];
      neg_old |= phi_old[v[k]] < 0;
      pos_old |= phi_old[v[k]] >= 0;
      neg |= val[k] < 0;
      pos |= val[k] >= 0;
    }
    /* the elements the surface lies in, before or after the step */
    if (!((neg_old && pos_old) || (neg && pos))) continue;
    const double gained = element_water(f, por, phi, el) -
                          element_water(f, por, phi_old, el) -
                          face_inflow(f, el, u, phi_old, phi, dt);
    if (!(fabs(gained) > noise * m->elem_volume[el])) continue;
    /* S = -dV/dc, the rate at which a uniform shift c of the element's
     * phi takes water out of it: about the surface's measure in the
     * element (times its porosity, over |grad phi|) */
    const double hc = f->e.havg[v[0]], c = probe * hc;
    const double S = (shifted_water(f, por, el, val, -c) -
                      shifted_water(f, por, el, val, c)) / (2 * c);
    /* an element whose water a shift of its surface barely changes (the
     * surface through a vertex or along a sliver) cannot take a correction:
     * below the rate of a surface a thousandth of the element long its
     * gain is left to the closing shift */
    if (!(S > probe * f->dim * m->elem_volume[el] / hc)) continue;
    for (int k = 0; k < nv; k++) {
      const breach_idx i = v[k];
      if (!f->vc_mark[i]) {
        f->vc_mark[i] = 1;
        f->vc_nodes[nn++] = i;
        num[i] = den[i] = 0;
      }
      num[i] += gained / nv;
      den[i] += S / nv;
    }
  }
  /* a node moves by the mean of its elements' uniform shifts c = gain /
   * S, weighted by their S: the shift that takes its elements' summed
   * gain out of their summed rate */
  for (breach_idx q = 0; q < nn; q++) {
    const breach_idx i = f->vc_nodes[q];
    f->vc_mark[i] = 0;
    /* a node whose phi a boundary imposes (an inlet's or a reservoir's
     * level) keeps it */
    if (!(den[i] > 0) || !isnan(f->res_level[i])) continue;
    const double h = f->e.hmin[i];
    phi[i] += fmax(-VC_MAX_SHIFT * h, fmin(VC_MAX_SHIFT * h, num[i] / den[i]));
  }
}

void fluid_volume_correct(struct fluid *f, const double *u, double *phi,
                          double target)
{
  /* secant on V(phi + delta w) = target, w in [0, 1] per node; V falls as delta grows.  A few
   * iterations reach round-off: V is piecewise smooth in delta */
  enum { ITERATIONS = 4 };
  /* [1] first secant step, as a fraction of the smallest element height:
   * small next to the drift it corrects, large next to round-off */
  const double first_step = 1e-3;
  /* [1] margin on the largest shift when sorting elements out: the
   * classification must hold for every trial shift */
  const double margin = 2.0;
  const double h = f->e.hmin[f->active[0]];
  const double reach = margin * fmax(first_step, VC_MAX_SHIFT) * h;
  const struct breach_mesh *m = f->mesh;
  const int nv = f->dim + 1;
  const double *por = breach_field_data(f->f_n, 0);
  double *w = f->vc_weight;
  breach_idx *nodes = f->vc_nodes;
  /* an element that no trial shift can cut keeps its volume (all of its
   * pore volume when wet, nothing when dry): only the others are
   * integrated again at each secant iteration, and only their nodes move
   * (listed in `nodes`; w is zero elsewhere, so that the other nodes'
   * phi would gain exact zeros) */
  breach_idx nc = 0, nn = 0;
  for (breach_idx el = 0; el < m->n_elems; el++) {
    const breach_idx *v = m->elem + (size_t)el * (size_t)nv;
    double lo = phi[v[0]], hi = phi[v[0]];
    for (int k = 1; k < nv; k++) {
      const double pk = phi[v[k]];
      lo = pk < lo ? pk : lo;
      hi = pk > hi ? pk : hi;
    }
    f->vol_el[el] = element_water(f, por, phi, el);
    if (lo < reach && hi >= -reach) {
      f->cut_elems[nc++] = el;
      for (int k = 0; k < nv; k++)
        if (!f->vc_mark[v[k]]) {
          f->vc_mark[v[k]] = 1;
          nodes[nn++] = v[k];
        }
    }
  }
  for (breach_idx q = 0; q < nn; q++) f->vc_mark[nodes[q]] = 0;
  /* the weight of a band node is the speed |u| that convected its level
   * set this step: the transport error of a step grows with the distance
   * |u| dt the surface travels, so the volume error arises where the water
   * moves, and a still surface (weight 0) is left as it is.  Normalised by
   * the largest weight, so that delta is the shift of the fastest node */
  double wmax = 0;
  for (breach_idx q = 0; q < nn; q++) {
    const breach_idx i = nodes[q];
    const double *ui = u + (size_t)i * (size_t)f->dim;
    double s2 = 0;
    for (int a = 0; a < f->dim; a++) s2 += ui[a] * ui[a];
    w[i] = sqrt(s2);
    wmax = fmax(wmax, w[i]);
  }
  f->vc_moved = wmax > 0;
  if (!f->vc_moved) return; /* nothing moved: no error to correct */
  for (breach_idx q = 0; q < nn; q++) w[nodes[q]] /= wmax;
  double d0 = 0, v0 = 0;
  for (breach_idx el = 0; el < m->n_elems; el++) v0 += f->vol_el[el];
  double d1 = first_step * h, v1;
  for (breach_idx q = 0; q < nn; q++) phi[nodes[q]] += d1 * w[nodes[q]];
  v1 = split_water(f, por, phi, nc);
  for (int it = 0; it < ITERATIONS && v1 != v0; it++) {
    double d2 = d1 + (target - v1) * (d1 - d0) / (v1 - v0);
    d2 = fmax(-VC_MAX_SHIFT * h, fmin(VC_MAX_SHIFT * h, d2));
    for (breach_idx q = 0; q < nn; q++)
      phi[nodes[q]] += (d2 - d1) * w[nodes[q]];
    d0 = d1;
    v0 = v1;
    d1 = d2;
    v1 = split_water(f, por, phi, nc);
  }
}
