/* fluid-levelset: boundary conditions and materials from the scene.
 *
 * `boundaries` is a list of {name, type, value, width}; every node of a
 * group's boundary faces takes the group's condition.  Fixed velocities
 * (noslip, velocity, discharge) win over slip at shared nodes, and among
 * them a later entry wins over an earlier one, so that listing the walls
 * after a lid makes the lid's corners walls.  A pressure condition is kept
 * independently of the velocity condition of the same node.  A pressure
 * boundary with a `level` is a reservoir face: p = value + rho g (level -
 * y) below the level, p = value above it, and the reservoir's surface is
 * imposed on the level set there.  A velocity or discharge inlet with a
 * `level` imposes the incoming stream's surface on the level set in the
 * same way: without it an inlet node the water leaves dry (a falling
 * sheet, a jet) takes no part in the flux, and less than the discharge
 * enters. */
#include "fluid.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* [1] cosine of the angle between face normals above which the faces
 * around a slip node count as one plane: a kink sharper than 30 degrees is
 * an edge (3D) or corner, where the velocity may only follow the edge */
#define FLUID_SLIP_SHARP_SIN 0.5
/* "group 'inlt' is not a boundary of the mesh (did you mean 'inlet'?)" */
static int unknown_group(struct fluid *f, const breach_snode *where,
                         const char *name, int dim, const char *what)
{
  /* candidates: the groups of that dimension (others stay NULL) */
  const char **names = breach_calloc(f->ctx, (size_t)f->mesh->n_groups + 1,
                                     sizeof *names);
  for (int g = 0; names && g < f->mesh->n_groups; g++)
    if (f->mesh->groups[g].dim == dim) names[g] = f->mesh->groups[g].name;
  const char *best = names ? breach_suggest(name, names, (size_t)f->mesh->n_groups) : NULL;
  free(names);
  if (best)
    return BREACH_ERROR(f->ctx, BREACH_ERR_INPUT, "%s: %s: the mesh has no %s "
                        "'%s' (did you mean '%s'?)", breach_snode_where(where),
                        f->name, what, name, best);
  /* nothing close: name what there is, so that a group missing from the
   * mesh (an inlet the mesh file does not tag) is told from a typo */
  char have[FLUID_MESSAGE_BYTES];
  size_t len = 0;
  have[0] = '\0';
  for (int g = 0; g < f->mesh->n_groups && len < sizeof have; g++) {
    if (f->mesh->groups[g].dim != dim) continue;
    int w = snprintf(have + len, sizeof have - len, "%s'%s'", len ? ", " : "",
                     f->mesh->groups[g].name);
    if (w > 0) len += (size_t)w;
  }
  return BREACH_ERROR(f->ctx, BREACH_ERR_INPUT, "%s: %s: the mesh has no %s "
                      "'%s' (it has %s)", breach_snode_where(where), f->name,
                      what, name, len ? have : "none");
}

static int parse_type(struct fluid *f, const breach_snode *n,
                      enum fluid_bc_type *type)
{
  static const char *const names[] = {"slip", "noslip", "wall_law",
                                      "velocity", "discharge", "pressure"};
  static const enum fluid_bc_type types[] = {
      FLUID_BC_SLIP, FLUID_BC_NOSLIP, FLUID_BC_WALL_LAW, FLUID_BC_VELOCITY,
      FLUID_BC_DISCHARGE, FLUID_BC_PRESSURE};
  const char *s = breach_snode_text(n);
  BREACH_CHECK(s, f->ctx, BREACH_ERR_INPUT, "%s: %s: boundary type must be "
               "one of slip|noslip|wall_law|velocity|discharge|pressure",
               breach_snode_where(n), f->name);
  for (size_t k = 0; k < sizeof names / sizeof *names; k++)
    if (strcmp(s, names[k]) == 0) {
      *type = types[k];
      return BREACH_OK;
    }
  return BREACH_ERROR(f->ctx, BREACH_ERR_INPUT, "%s: %s: boundary type '%s' is "
                      "not one of slip|noslip|wall_law|velocity|discharge|pressure",
                      breach_snode_where(n), f->name, s);
}

/* Add direction nrm to the orthonormal constraint set of slip node i unless
 * it lies (nearly) in the span of the directions already there. */
static void slip_add(struct fluid *f, breach_idx i, const double *nrm)
{
  const int d = f->dim;
  double *basis = f->slip_basis + (size_t)i * (size_t)(d * d);
  double r[FLUID_MAX_DIM];
  for (int a = 0; a < d; a++) r[a] = nrm[a];
  for (int k = 0; k < f->slip_k[i]; k++) {
    double dot = 0;
    for (int a = 0; a < d; a++) dot += r[a] * basis[k * d + a];
    for (int a = 0; a < d; a++) r[a] -= dot * basis[k * d + a];
  }
  double len = 0;
  for (int a = 0; a < d; a++) len += r[a] * r[a];
  len = sqrt(len);
  if (f->slip_k[i] >= d || len < FLUID_SLIP_SHARP_SIN) return;
  for (int a = 0; a < d; a++) basis[f->slip_k[i] * d + a] = r[a] / len;
  f->slip_k[i]++;
}

/* Mean outward normal of the faces of tag, and the measure through which
 * a unit velocity -normal at the group's nodes carries water in the
 * discrete continuity equation: int (sum of the group's N_i) n.normal over
 * every boundary face touching the group, so that the faces next to the
 * group (whose other nodes are walls) count with their share and the
 * imposed discharge is the one that enters (bc.c: fluid_boundary_flux). */
static void group_measure(const struct fluid *f, int tag, double *area,
                          double *normal)
{
  const struct breach_mesh *m = f->mesh;
  const int d = f->dim;
  *area = 0;
  for (int a = 0; a < d; a++) normal[a] = 0;
  for (breach_idx b = 0; b < m->n_bfaces; b++) {
    if (m->bface_tag[b] != tag) continue;
    for (int a = 0; a < d; a++)
      normal[a] += m->bface_area[b] * m->bface_normal[(size_t)b * (size_t)d + (size_t)a];
  }
  double len = 0;
  for (int a = 0; a < d; a++) len += normal[a] * normal[a];
  len = sqrt(len);
  for (int a = 0; a < d; a++) normal[a] = len > 0 ? normal[a] / len : 0;
  for (breach_idx i = 0; i < f->n; i++) f->mark[i] = 0;
  for (breach_idx b = 0; b < m->n_bfaces; b++)
    if (m->bface_tag[b] == tag)
      for (int c = 0; c < d; c++) f->mark[m->bface[(size_t)b * (size_t)d + (size_t)c]] = 1;
  for (breach_idx b = 0; b < m->n_bfaces; b++) {
    double nn = 0, share = 0;
    for (int a = 0; a < d; a++)
      nn += normal[a] * m->bface_normal[(size_t)b * (size_t)d + (size_t)a];
    for (int c = 0; c < d; c++)
      share += f->mark[m->bface[(size_t)b * (size_t)d + (size_t)c]] ? 1.0 / d : 0.0;
    *area += share * nn * m->bface_area[b];
  }
  for (breach_idx i = 0; i < f->n; i++) f->mark[i] = 0;
}

/* Read one entry's velocity: [m/s] vector, or the discharge as a uniform
 * normal inflow over the group. */
static int entry_velocity(struct fluid *f, const breach_snode *entry,
                          enum fluid_bc_type type, int tag, double *u,
                          struct fluid_inlet *inlet)
{
  const int d = f->dim;
  const breach_snode *value = breach_snode_get(entry, "value");
  for (int a = 0; a < d; a++) u[a] = 0;
  if (type == FLUID_BC_NOSLIP) return BREACH_OK;
  BREACH_CHECK(value, f->ctx, BREACH_ERR_INPUT, "%s: %s: a boundary of type "
               "%s needs a value", breach_snode_where(entry), f->name,
               type == FLUID_BC_VELOCITY ? "velocity" : "discharge");
  if (type == FLUID_BC_VELOCITY) {
    size_t len = 0;
    BREACH_CALL(breach_snode_doubles(f->ctx, value, "m/s", u, (size_t)d, &len));
    BREACH_CHECK(len == (size_t)d, f->ctx, BREACH_ERR_INPUT, "%s: %s: a "
                 "velocity needs %d components, got %zu",
                 breach_snode_where(value), f->name, d, len);
    return BREACH_OK;
  }
  const breach_snode *width = breach_snode_get(entry, "width");
  double q, w = 1.0, area, normal[FLUID_MAX_DIM];
  if (d == 2 && !width) {
    BREACH_CALL(breach_snode_double(f->ctx, value, "m^2/s", &q));
  } else {
    BREACH_CALL(breach_snode_double(f->ctx, value, "m^3/s", &q));
    if (width) {
      BREACH_CHECK(d == 2, f->ctx, BREACH_ERR_INPUT, "%s: %s: width applies "
                   "to 2D meshes only", breach_snode_where(width), f->name);
      BREACH_CALL(breach_snode_double(f->ctx, width, "m", &w));
      BREACH_CHECK(w > 0, f->ctx, BREACH_ERR_INPUT, "%s: %s: width must be "
                   "positive, got %g m", breach_snode_where(width), f->name, w);
    }
  }
  group_measure(f, tag, &area, normal);
  BREACH_CHECK(area > 0, f->ctx, BREACH_ERR_INPUT, "%s: %s: the group has no "
               "boundary faces to carry a discharge", breach_snode_where(entry),
               f->name);
  for (int a = 0; a < d; a++) u[a] = -q / w / area * normal[a];
  inlet->q = q / w;
  for (int a = 0; a < d; a++) inlet->normal[a] = normal[a];
  return BREACH_OK;
}

/* Closed walls.  A wall face (slip, no-slip, wall law) none of whose nodes
 * lies on an open face (an inlet, a pressure face, a free boundary) is
 * closed: the ledger leaves it out, since what the discrete velocity
 * carries through it (at corners, where a node's normal is an average of
 * its faces') is a volume error, which the volume correction removes.  A
 * wall face next to an open face carries a share of that face's water (the
 * velocity is linear between their nodes) and counts.  The nodes of the
 * faces that count are open (node_open); the dry band's other wall nodes
 * get the slip condition too (fluid_bc_apply_dry), so that water does not
 * pass the wall where the surface meets it, while the open ones keep their
 * extrapolated velocity, through which a discharge enters as its measure
 * assumes (group_measure). */
static void close_walls(struct fluid *f)
{
  const struct breach_mesh *m = f->mesh;
  const int d = f->dim;
  unsigned char *open = f->node_open;
  for (breach_idx b = 0; b < m->n_bfaces; b++)
    if (!f->bface_closed[b])
      for (int c = 0; c < d; c++) open[m->bface[(size_t)b * (size_t)d + (size_t)c]] = FLUID_OPEN;
  for (breach_idx b = 0; b < m->n_bfaces; b++)
    for (int c = 0; c < d && f->bface_closed[b]; c++)
      if (open[m->bface[(size_t)b * (size_t)d + (size_t)c]]) f->bface_closed[b] = 2;
  /* the wall faces next to open faces count, and so do their nodes */
  for (breach_idx b = 0; b < m->n_bfaces; b++) {
    if (f->bface_closed[b] != 2) continue;
    f->bface_closed[b] = 0;
    for (int c = 0; c < d; c++) open[m->bface[(size_t)b * (size_t)d + (size_t)c]] = FLUID_OPEN;
  }
  /* a wall face with an inlet node (a given nonzero velocity): its wall
   * nodes are open but beside an inlet (FLUID_OPEN_BESIDE_INLET) */
  for (breach_idx b = 0; b < m->n_bfaces; b++) {
    const breach_idx *v = m->bface + (size_t)b * (size_t)d;
    bool inlet = false, wall = false;
    for (int c = 0; c < d; c++) {
      const double *uf = f->ufix + (size_t)v[c] * (size_t)d;
      double speed2 = 0;
      for (int a = 0; a < d; a++) speed2 += uf[a] * uf[a];
      inlet |= f->node_bc[v[c]] == FLUID_NODE_FIXED && speed2 > 0;
      wall |= f->node_bc[v[c]] == FLUID_NODE_SLIP;
    }
    if (inlet && wall)
      for (int c = 0; c < d; c++)
        if (f->node_bc[v[c]] == FLUID_NODE_SLIP) open[v[c]] = FLUID_OPEN_BESIDE_INLET;
  }
}

/* The open faces that touch a discharge's node and the discharges' nodes
 * (fluid_bc_discharge's work each step), after close_walls. */
static int inlet_lists(struct fluid *f)
{
  const struct breach_mesh *m = f->mesh;
  const int d = f->dim;
  free(f->inlet_faces);
  free(f->inlet_nodes);
  f->inlet_faces = f->inlet_nodes = NULL;
  f->n_inlet_faces = f->n_inlet_nodes = 0;
  if (f->n_inlets == 0) return BREACH_OK;
  for (int pass = 0; pass < 2; pass++) {
    breach_idx nf = 0, nn = 0;
    for (breach_idx b = 0; b < m->n_bfaces; b++) {
      if (f->bface_closed[b]) continue;
      bool touches = false;
      for (int c = 0; c < d; c++)
        touches |= f->inlet_of[m->bface[(size_t)b * (size_t)d + (size_t)c]] >= 0;
      if (touches && pass) f->inlet_faces[nf] = b;
      nf += touches;
    }
    for (breach_idx i = 0; i < f->n; i++) {
      if (f->inlet_of[i] >= 0 && pass) f->inlet_nodes[nn] = i;
      nn += f->inlet_of[i] >= 0;
    }
    if (!pass) {
      f->inlet_faces = breach_alloc(f->ctx, (size_t)nf + 1, sizeof *f->inlet_faces, f->name);
      f->inlet_nodes = breach_alloc(f->ctx, (size_t)nn + 1, sizeof *f->inlet_nodes, f->name);
      if (!f->inlet_faces || !f->inlet_nodes) return BREACH_ERR_NOMEM;
    }
    f->n_inlet_faces = nf;
    f->n_inlet_nodes = nn;
  }
  return BREACH_OK;
}

int fluid_bc_read(struct fluid *f, const breach_snode *list)
{
  const struct breach_mesh *m = f->mesh;
  const int d = f->dim;
  for (breach_idx i = 0; i < f->n; i++) {
    f->res_level[i] = NAN;
    f->inlet_of[i] = -1;
  }
  if (!list || breach_snode_kind(list) == BREACH_SNODE_NULL) return BREACH_OK;
  BREACH_CHECK(breach_snode_kind(list) == BREACH_SNODE_SEQ, f->ctx,
               BREACH_ERR_INPUT, "%s: %s: boundaries must be a list of "
               "{name, type, ...}", breach_snode_where(list), f->name);
  /* pass 1: fixed velocities and pressures, in order; pass 2: slip */
  for (int pass = 0; pass < 2; pass++) {
    for (size_t k = 0; k < breach_snode_size(list); k++) {
      const breach_snode *entry = breach_snode_at(list, k);
      BREACH_CHECK(breach_snode_kind(entry) == BREACH_SNODE_MAP, f->ctx,
                   BREACH_ERR_INPUT, "%s: %s: a boundary is a map {name, type, "
                   "...}", breach_snode_where(entry), f->name);
      const breach_snode *nn = breach_snode_get(entry, "name");
      const breach_snode *tn = breach_snode_get(entry, "type");
      BREACH_CHECK(nn && breach_snode_text(nn), f->ctx, BREACH_ERR_INPUT,
                   "%s: %s: a boundary needs a name (a boundary group of the "
                   "mesh)", breach_snode_where(entry), f->name);
      BREACH_CHECK(tn, f->ctx, BREACH_ERR_INPUT, "%s: %s: boundary '%s' needs "
                   "a type (slip|noslip|wall_law|velocity|discharge|pressure)",
                   breach_snode_where(entry), f->name, breach_snode_text(nn));
      enum fluid_bc_type type = FLUID_BC_SLIP;
      BREACH_CALL(parse_type(f, tn, &type));
      const char *gname = breach_snode_text(nn);
      int tag = breach_mesh_group_tag(m, gname, d - 1);
      if (tag < 0) return unknown_group(f, nn, gname, d - 1, "boundary group");
      const bool slip = type == FLUID_BC_SLIP || type == FLUID_BC_WALL_LAW;
      if ((pass == 1) != slip) continue;
      double u[FLUID_MAX_DIM], p = 0, level = NAN;
      const breach_snode *ln = breach_snode_get(entry, "level");
      BREACH_CHECK(!ln || type == FLUID_BC_PRESSURE ||
                       type == FLUID_BC_VELOCITY || type == FLUID_BC_DISCHARGE,
                   f->ctx, BREACH_ERR_INPUT, "%s: %s: a level applies to "
                   "pressure, velocity and discharge boundaries only",
                   breach_snode_where(ln), f->name);
      if (ln) BREACH_CALL(breach_snode_double(f->ctx, ln, "m", &level));
      if (type == FLUID_BC_PRESSURE) {
        const breach_snode *value = breach_snode_get(entry, "value");
        if (value) BREACH_CALL(breach_snode_double(f->ctx, value, "Pa", &p));
      } else if (!slip) {
        struct fluid_inlet inlet = {0};
        BREACH_CALL(entry_velocity(f, entry, type, tag, u, &inlet));
        if (type == FLUID_BC_DISCHARGE) {
          BREACH_CHECK(f->n_inlets < FLUID_MAX_INLETS, f->ctx, BREACH_ERR_INPUT,
                       "%s: %s: more than %d discharge boundaries (give adjoining "
                       "inlets one boundary group)",
                       breach_snode_where(entry), f->name, FLUID_MAX_INLETS);
          f->inlets[f->n_inlets++] = inlet;
        }
      }
      for (breach_idx b = 0; b < m->n_bfaces; b++) {
        if (m->bface_tag[b] != tag) continue;
        f->bface_closed[b] = slip || type == FLUID_BC_NOSLIP;
        const double *nrm = m->bface_normal + (size_t)b * (size_t)d;
        for (int c = 0; c < d; c++) {
          breach_idx i = m->bface[(size_t)b * (size_t)d + (size_t)c];
          if (type == FLUID_BC_PRESSURE) {
            const double y = m->x[(size_t)i * (size_t)d + (size_t)(d - 1)];
            f->pfixed[i] = 1;
            f->pfix[i] = p;
            if (ln) {
              f->pfix[i] += f->rho * fabs(f->g[d - 1]) * fmax(level - y, 0.0);
              f->res_level[i] = level;
              for (int a = 0; a < d; a++)
                f->res_normal[(size_t)i * (size_t)d + (size_t)a] +=
                    m->bface_area[b] * nrm[a];
            }
          } else if (slip) {
            if (f->node_bc[i] == FLUID_NODE_FIXED) continue;
            f->node_bc[i] = FLUID_NODE_SLIP;
            slip_add(f, i, nrm);
            if (type == FLUID_BC_WALL_LAW)
              f->wall_area[i] += m->bface_area[b] / d;
          } else {
            f->node_bc[i] = FLUID_NODE_FIXED;
            f->inlet_of[i] = type == FLUID_BC_DISCHARGE ? f->n_inlets - 1 : -1;
            for (int a = 0; a < d; a++) f->ufix[(size_t)i * (size_t)d + (size_t)a] = u[a];
            /* an inlet with a level: the incoming stream's surface, so
             * that the inlet's nodes below it stay wet and the whole
             * discharge enters (bc: fluid_bc_level_set) */
            if (ln) {
              f->res_level[i] = level;
              for (int a = 0; a < d; a++)
                f->res_normal[(size_t)i * (size_t)d + (size_t)a] +=
                    m->bface_area[b] * nrm[a];
            }
          }
        }
      }
    }
  }
  close_walls(f);
  return inlet_lists(f);
}

/* The velocity conditions of node i on u: a given velocity (unless
 * slip_only) or the slip projection. */
static void apply_node(const struct fluid *f, breach_idx i, double *u,
                       bool slip_only)
{
  const int d = f->dim;
  double *ui = u + (size_t)i * (size_t)d;
  if (f->node_bc[i] == FLUID_NODE_FIXED && !slip_only) {
    for (int a = 0; a < d; a++) ui[a] = f->ufix[(size_t)i * (size_t)d + (size_t)a];
  } else if (f->node_bc[i] == FLUID_NODE_SLIP) {
    const double *basis = f->slip_basis + (size_t)i * (size_t)(d * d);
    for (int k = 0; k < f->slip_k[i]; k++) {
      double dot = 0;
      for (int a = 0; a < d; a++) dot += ui[a] * basis[k * d + a];
      for (int a = 0; a < d; a++) ui[a] -= dot * basis[k * d + a];
    }
  }
}

void fluid_bc_apply(const struct fluid *f, double *u)
{
#pragma omp parallel for schedule(static)
  for (breach_idx q = 0; q < f->n_active; q++)
    apply_node(f, f->active[q], u, false);
}

void fluid_bc_apply_dry(const struct fluid *f, double *u)
{
#pragma omp parallel for schedule(static)
  for (breach_idx q = f->n_active; q < f->n_band; q++) {
    const breach_idx i = f->band[q];
    /* a discharge's dry node carries its velocity too, so that what enters
     * through the faces the surface cuts is what fluid_bc_discharge
     * measured (its extrapolated velocity let 0.3 % more in through a 3D
     * inlet half under water) */
    if (f->inlet_of[i] >= 0) apply_node(f, i, u, false);
    else if (f->node_open[i] != FLUID_OPEN) apply_node(f, i, u, true);
  }
}

int fluid_materials_read(struct fluid *f, const breach_snode *list)
{
  const struct breach_mesh *m = f->mesh;
  const int nv = f->dim + 1;
  double *por = breach_field_data(f->f_n, 0);
  double *dia = breach_field_data(f->f_d, 0);
  for (breach_idx i = 0; i < f->n; i++) {
    por[i] = 1.0;
    dia[i] = 0.0;
  }
  if (!list || breach_snode_kind(list) == BREACH_SNODE_NULL) return BREACH_OK;
  BREACH_CHECK(breach_snode_kind(list) == BREACH_SNODE_SEQ, f->ctx,
               BREACH_ERR_INPUT, "%s: %s: materials must be a list of "
               "{region, porosity, diameter}", breach_snode_where(list), f->name);
  for (size_t k = 0; k < breach_snode_size(list); k++) {
    const breach_snode *entry = breach_snode_at(list, k);
    BREACH_CHECK(breach_snode_kind(entry) == BREACH_SNODE_MAP, f->ctx,
                 BREACH_ERR_INPUT, "%s: %s: a material is a map {region, "
                 "porosity, diameter}", breach_snode_where(entry), f->name);
    const breach_snode *rn = breach_snode_get(entry, "region");
    const breach_snode *pn = breach_snode_get(entry, "porosity");
    const breach_snode *dn = breach_snode_get(entry, "diameter");
    BREACH_CHECK(rn && breach_snode_text(rn) && pn, f->ctx, BREACH_ERR_INPUT,
                 "%s: %s: a material needs region and porosity",
                 breach_snode_where(entry), f->name);
    const char *rname = breach_snode_text(rn);
    int tag = breach_mesh_group_tag(m, rname, f->dim);
    if (tag < 0) return unknown_group(f, rn, rname, f->dim, "region");
    double n, D = 0;
    BREACH_CALL(breach_snode_double(f->ctx, pn, "1", &n));
    BREACH_CHECK(n > 0 && n <= 1, f->ctx, BREACH_ERR_INPUT, "%s: %s: porosity "
                 "must lie in (0, 1], got %g", breach_snode_where(pn), f->name, n);
    if (dn) BREACH_CALL(breach_snode_double(f->ctx, dn, "m", &D));
    BREACH_CHECK(n == 1 || (dn && D > 0), f->ctx, BREACH_ERR_INPUT,
                 "%s: %s: a porous material (porosity %g) needs a positive "
                 "diameter, got %g m", breach_snode_where(dn ? dn : entry),
                 f->name, n, D);
    BREACH_CHECK(D >= 0, f->ctx, BREACH_ERR_INPUT, "%s: %s: diameter must not "
                 "be negative, got %g m", breach_snode_where(dn), f->name, D);
    /* a node takes the least porous material around it, so a porous block
     * includes its boundary nodes */
    for (breach_idx e = 0; e < m->n_elems; e++) {
      if (m->elem_region[e] != tag) continue;
      for (int c = 0; c < nv; c++) {
        breach_idx i = m->elem[(size_t)e * (size_t)nv + (size_t)c];
        if (n < por[i]) {
          por[i] = n;
          dia[i] = D;
        }
      }
    }
  }
  return BREACH_OK;
}

void fluid_bc_level_set(const struct fluid *f, const double *u, double *phi)
{
  const struct breach_mesh *m = f->mesh;
  const int d = f->dim;
  for (breach_idx i = 0; i < f->n; i++) {
    if (isnan(f->res_level[i])) continue;
    const double y = m->x[(size_t)i * (size_t)d + (size_t)(d - 1)];
    double un = 0;
    for (int a = 0; a < d; a++)
      un += u[(size_t)i * (size_t)d + (size_t)a] *
            f->res_normal[(size_t)i * (size_t)d + (size_t)a];
    /* entering water carries the reservoir's surface in; leaving water
     * keeps its own, which the reservoir submerges below its level */
    phi[i] = un < 0 ? y - f->res_level[i] : fmin(phi[i], y - f->res_level[i]);
  }
}

/* w[c * d + e] = int_F N_c N_e chi(phi < 0) / |F| over a boundary face of
 * d nodes with level-set values ph (linear on the face): the water's part
 * of the face's consistent mass matrix.  Exact: the wet part is a segment
 * (2D, Simpson's rule) or a polygon clipped from the triangle and cut into
 * triangles (3D, the edge-midpoint rule), and the integrand is quadratic.
 * A wet face gives 1/3, 1/6 (segment) and 1/6, 1/12 (triangle). */
void fluid_face_water_mass(int d, const double *ph, double *w)
{
  for (int k = 0; k < d * d; k++) w[k] = 0;
  if (d == 2) {
    double a = 0, b = 1;
    if (ph[0] < 0 && ph[1] < 0) {
      /* wet */
    } else if (ph[0] >= 0 && ph[1] >= 0) {
      return;
    } else {
      const double sc = ph[0] / (ph[0] - ph[1]);
      if (ph[0] < 0) b = sc;
      else a = sc;
    }
    const double s3[3] = {a, 0.5 * (a + b), b}, ws[3] = {1, 4, 1};
    for (int q = 0; q < 3; q++) {
      const double n[2] = {1 - s3[q], s3[q]};
      for (int c = 0; c < 2; c++)
        for (int e = 0; e < 2; e++)
          w[c * 2 + e] += (b - a) / 6.0 * ws[q] * n[c] * n[e];
    }
    return;
  }
  /* triangle: clip the barycentric triangle to phi < 0 */
  double poly[4][3], out[4][3];
  int np = 3;
  for (int k = 0; k < 3; k++)
    for (int c = 0; c < 3; c++) poly[k][c] = k == c;
  int no = 0;
  for (int k = 0; k < np; k++) {
    const double *P = poly[k], *Q = poly[(k + 1) % np];
    const double fp = P[0] * ph[0] + P[1] * ph[1] + P[2] * ph[2];
    const double fq = Q[0] * ph[0] + Q[1] * ph[1] + Q[2] * ph[2];
    if (fp < 0)
      for (int c = 0; c < 3; c++) out[no][c] = P[c];
    no += fp < 0;
    if ((fp < 0) != (fq < 0)) {
      const double t = fp / (fp - fq);
      for (int c = 0; c < 3; c++) out[no][c] = P[c] + t * (Q[c] - P[c]);
      no++;
    }
  }
  for (int t = 1; t + 1 < no; t++) {
    const double *P = out[0], *Q = out[t], *R = out[t + 1];
    /* area fraction of the sub-triangle: |det| of its barycentric rows */
    const double area = fabs(P[0] * (Q[1] * R[2] - Q[2] * R[1]) -
                             P[1] * (Q[0] * R[2] - Q[2] * R[0]) +
                             P[2] * (Q[0] * R[1] - Q[1] * R[0]));
    const double *V[3] = {P, Q, R};
    for (int q = 0; q < 3; q++) {
      double mid[3];
      for (int c = 0; c < 3; c++) mid[c] = 0.5 * (V[q][c] + V[(q + 1) % 3][c]);
      for (int c = 0; c < 3; c++)
        for (int e = 0; e < 3; e++) w[c * 3 + e] += area / 3.0 * mid[c] * mid[e];
    }
  }
}

/* Whether the ledger counts the face flux at node i (fluid_boundary_flux):
 * every wet node, and with thin_film the dry band nodes too. */
static bool flux_counted(const struct fluid *f, breach_idx i)
{
  return f->thin_film ? f->layer[i] >= 0 : f->layer[i] == 0;
}

/* The measure M of a discharge group at this phi: the flux the ledger
 * counts (fluid_boundary_flux) through every face that counts, when the
 * group's nodes carry a unit inflow along -normal and every other node
 * none.  The wall nodes beside the group are slip (fluid_bc_apply_dry), so
 * they carry none through the faces they share with it; the inlet's
 * velocity q / M then brings in q.  The static measure of the whole faces
 * (group_measure) over-counted the faces the surface cuts and the wall
 * faces beside the inlet, whose water is only the part below the
 * surface. */
void fluid_bc_discharge(struct fluid *f, const double *phi)
{
  if (f->n_inlets == 0) return;
  const struct breach_mesh *m = f->mesh;
  const int d = f->dim;
  double measure[FLUID_MAX_INLETS] = {0};
  for (breach_idx q = 0; q < f->n_inlet_faces; q++) {
    const breach_idx b = f->inlet_faces[q];
    const breach_idx *v = m->bface + (size_t)b * (size_t)d;
    int k = -1;
    for (int c = 0; c < d && k < 0; c++) k = f->inlet_of[v[c]];
    if (k < 0) continue;
    const double *nrm = m->bface_normal + (size_t)b * (size_t)d;
    double ph[FLUID_MAX_DIM], w[FLUID_MAX_DIM * FLUID_MAX_DIM], nn = 0;
    for (int c = 0; c < d; c++) ph[c] = f->free_surface ? phi[v[c]] : -1.0;
    for (int a = 0; a < d; a++) nn -= f->inlets[k].normal[a] * nrm[a];
    fluid_face_water_mass(d, ph, w);
    for (int c = 0; c < d; c++) {
      if (!flux_counted(f, v[c])) continue;
      for (int e = 0; e < d; e++)
        if (f->inlet_of[v[e]] == k) measure[k] -= w[c * d + e] * nn * m->bface_area[b];
    }
  }
  for (breach_idx q = 0; q < f->n_inlet_nodes; q++) {
    const breach_idx i = f->inlet_nodes[q];
    const int k = f->inlet_of[i];
    if (!(measure[k] > 0)) continue;
    for (int a = 0; a < d; a++)
      f->ufix[(size_t)i * (size_t)d + (size_t)a] =
          -f->inlets[k].q / measure[k] * f->inlets[k].normal[a];
  }
}

void fluid_bc_inlets(const struct fluid *f, double *u)
{
  const int d = f->dim;
  for (breach_idx q = 0; q < f->n_inlet_nodes; q++) {
    const breach_idx i = f->inlet_nodes[q];
    for (int a = 0; a < d; a++)
      u[(size_t)i * (size_t)d + (size_t)a] = f->ufix[(size_t)i * (size_t)d + (size_t)a];
  }
}

void fluid_boundary_flux(struct fluid *f, const double *ustar)
{
  const struct breach_mesh *m = f->mesh;
  const int d = f->dim;
  const struct breach_csr *A = f->A;
  const double *phi = breach_field_data(f->f_phi, 0);
  for (breach_idx i = 0; i < f->n; i++) f->bface_flux[i] = 0;
  for (breach_idx b = 0; b < m->n_bfaces; b++) {
    if (f->bface_closed[b]) continue; /* close_walls */
    const breach_idx *v = m->bface + (size_t)b * (size_t)d;
    const double *nrm = m->bface_normal + (size_t)b * (size_t)d;
    double un[FLUID_MAX_DIM], ph[FLUID_MAX_DIM];
    double w[FLUID_MAX_DIM * FLUID_MAX_DIM];
    for (int c = 0; c < d; c++) {
      un[c] = 0;
      ph[c] = f->free_surface ? phi[v[c]] : -1.0;
      for (int a = 0; a < d; a++)
        un[c] += ustar[(size_t)v[c] * (size_t)d + (size_t)a] * nrm[a];
    }
    /* the water passes the wet part of the face only (the whole face of
     * a wet node, the reference's flux, over-counted an inflow the
     * surface cuts and drained films through outfalls; docs/
     * theory-fluid.md, "Thin films", item 3) */
    fluid_face_water_mass(d, ph, w);
    for (int c = 0; c < d; c++) {
      double s = 0;
      for (int e = 0; e < d; e++) s += w[c * d + e] * un[e];
      f->bface_flux[v[c]] += s * m->bface_area[b];
    }
  }
  /* every wet node of the faces that count, and with thin_film the dry
   * node of a face the surface cuts too: over a film its extrapolated
   * velocity is the film's, and its share of the wet part is water the
   * film carries out (d^2 / 2h of a film d deep: 16 % of it at d = 0.32
   * h).  Without the option that share is left out: counted in a sheet
   * 3 elements deep entering at 1.8 m/s, the ledger's inflow and outflow
   * grew together from the moment the front reached the outfall (0.7 s)
   * until the run failed at 1.5 s.  Where the pressure is given a wet
   * node's continuity is not enforced, and the residual of its row is
   * what leaves through it besides the face flux */
  double in = 0, out = 0;
  for (breach_idx i = 0; i < f->n; i++) {
    if (!flux_counted(f, i) || (f->bface_flux[i] == 0 && !f->pfixed[i]))
      continue;
    double r = 0;
    if (f->pfixed[i] && f->layer[i] == 0) {
      r = -f->b_full[i];
      for (breach_idx k = A->row_ptr[i]; k < A->row_ptr[i + 1]; k++)
        r += f->a_full[k] * f->dp[A->col[k]];
    }
    double q = f->bface_flux[i] - r / f->rho;
    if (q < 0) in -= q;
    else out += q;
  }
  f->flux_in = in;
  f->flux_out = out;
}
