/* fluid-levelset: private declarations shared by the files of the module.
 *
 * Everything is stored per node or per node pair (the CSR of mesh->n2n, row
 * i holding i itself and its neighbours j), so that every sweep of the time
 * loop is a gather over a row: no atomics, results independent of the
 * number of threads.  See docs/theory-fluid.md. */
#ifndef BREACH_FLUID_H
#define BREACH_FLUID_H

#include <breach/plugin.h>

#include <stdbool.h>
#include <stdio.h>

#define FLUID_MAX_DIM 3
/* Discharge boundaries of one instance (a scene has one or two). */
#define FLUID_MAX_INLETS 16
/* Bytes of a message kept while another one is composed. */
#define FLUID_MESSAGE_BYTES 512

/* How a boundary group constrains the flow. */
enum fluid_bc_type {
  FLUID_BC_SLIP = 1,      /* no flow through the wall, free tangential */
  FLUID_BC_NOSLIP = 2,    /* velocity zero */
  FLUID_BC_VELOCITY = 3,  /* velocity given */
  FLUID_BC_DISCHARGE = 4, /* uniform normal inflow carrying a discharge */
  FLUID_BC_PRESSURE = 5,  /* pressure given, velocity free */
  FLUID_BC_WALL_LAW = 6,  /* slip with the log-law wall shear stress */
};

/* A function inlined wherever it is called: the per-node bodies of the
 * sweeps, called with the dimension as a constant (2 or 3) so that their
 * loops over the components unroll. */
#define FLUID_INLINE static inline __attribute__((always_inline))

/* Preconditioner of the pressure iterations. */
enum fluid_pressure_solver {
  FLUID_PRESSURE_CHOLESKY = 0, /* the last CHOLMOD factor, refactorised */
  FLUID_PRESSURE_JACOBI = 1,   /* the diagonal, warm-started */
  FLUID_PRESSURE_AMG = 2,      /* a BoomerAMG V-cycle, warm-started */
  FLUID_PRESSURE_DIC = 3,      /* diagonal incomplete Cholesky, warm-started */
  FLUID_PRESSURE_KINDS = 4,
  FLUID_PRESSURE_AUTO = 4,     /* one of the above per step (step.c) */
};

/* [1] CG iterations a kept multigrid hierarchy may lose, summed over the
 * solves since its setup (each solve's count beyond the first solve's),
 * before it is set up again: the hierarchy goes stale as the wet set and
 * dt drift, and a setup costs 35 to 45 V-cycles (2D and 3D dam breaks, a
 * porous column: docs/theory-fluid.md), an iteration about 1.5 (a
 * V-cycle, a product with A, three dot products), so 25 lost iterations
 * pay for one setup.  A count, not a time, so that runs repeat. */
#define FLUID_AMG_SETUP_ITERATIONS 25

/* What the pressure solver of one kind did over a run. */
struct fluid_solver_counts {
  long steps;              /* pressure solves with this kind */
  long iterations;         /* CG iterations (a direct solve counts 0) */
  long max_iterations;
  long setups;             /* factorisations or multigrid setups */
  long fallbacks;          /* DIC: steps without a factor (the diagonal) */
  double rows;             /* free (wet) rows summed over the solves */
  double time_setup;       /* [s] of those */
  double time_solve;       /* [s] the rest of the pressure solve */
};

struct fluid_amg_stats {
  long setups, cycles;
  double time_setup, time_cycles; /* [s] */
  int levels;              /* of the last hierarchy */
};
struct fluid_amg;

/* Velocity constraint of a node (after merging every group it is on). */
enum fluid_node_bc {
  FLUID_NODE_FREE = 0,
  FLUID_NODE_FIXED = 1,   /* velocity = ufix */
  FLUID_NODE_SLIP = 2,    /* normal components along slip_basis removed */
};

/* Values of node_open (bc.c: close_walls). */
enum fluid_node_open {
  FLUID_CLOSED = 0,            /* on closed walls only, or not on the boundary */
  FLUID_OPEN = 1,              /* on an open face: keeps its extrapolated velocity when dry */
  FLUID_OPEN_BESIDE_INLET = 2, /* a wall node of a wall face with an inlet node: slip when dry */
};

/* Pre-computed edge operators (CSR over mesh->n2n, nnz entries). */
struct fluid_edges {
  breach_idx nnz;
  double *gij;            /* nnz * dim: G_ij = int N_i grad N_j [m^(d-1)] */
  double *gji;            /* nnz * dim: int N_j grad N_i */
  double *lap;            /* nnz * dim * dim: int grad N_i (x) grad N_j */
  double *lsc;            /* nnz: int grad N_i . grad N_j [m^(d-2)] */
  breach_idx *diag;       /* n: position of (i, i) in row i */
  double *mass;           /* n: lumped mass [m^d] */
  double *hmin;           /* n: smallest element height around the node [m] */
  double *havg;           /* n: sqrt(2 m) (2D), cbrt(6 m) (3D) [m] */
};

struct fluid {
  const struct breach_env *env;
  breach_ctx *ctx;
  const struct breach_mesh *mesh;
  const char *name;
  int dim;
  breach_idx n;

  /* parameters */
  double rho;             /* [kg/m^3] */
  double mu;              /* [Pa s] */
  double nu;              /* [m^2/s] */
  double g[FLUID_MAX_DIM]; /* [m/s^2] */
  double cfl, cfl_reject; /* [1] */
  double stab_conv, stab_pres; /* [1] factors of 1/dt in tau */
  double stab_porous;     /* [1] largest tau alpha of the pressure tau */
  bool own_materials;     /* porosity/diameter set from `materials` */
  const struct breach_instance *law;

  /* fields */
  breach_field *f_u, *f_p, *f_phi, *f_n, *f_d, *f_us;
  breach_field *f_frac;   /* water_fraction, per element */
  breach_timer *t_frac;   /* its computation */

  struct fluid_edges e;

  /* boundary conditions per node */
  unsigned char *node_bc;  /* enum fluid_node_bc */
  double *ufix;            /* n * dim */
  int *slip_k;             /* constrained directions of a slip node */
  double *slip_basis;      /* n * dim * dim, orthonormal */
  double *wall_area;       /* n: [m^(d-1)] wall-law face measure per node */
  double *beta;            /* n: [1/s] wall friction per unit mass */
  unsigned char *pfixed;   /* pressure given (outlet) */
  double *pfix;            /* n */
  bool has_pfix;           /* some boundary gives the pressure */
  /* reservoir faces (pressure with a `level`): hydrostatic pressure below
   * the level, and the reservoir's surface imposed on phi (bc.c); inlets
   * with a `level`: the incoming stream's surface imposed on phi */
  double *res_level;       /* n: [m] reservoir level, NAN: none */
  double *res_normal;      /* n * dim: outward normal (area-weighted sum) */
  bool pinned;             /* no pressure condition and no dry node:
                              node 0 holds p = 0 */

  /* free surface: wet nodes (momentum and pressure) and the band of wet
   * nodes and extrapolation layers (level set, extrapolation) */
  bool free_surface;      /* `initial` gave water and air */
  int n_layers;           /* dry layers kept active */
  int redistance_every;   /* steps between re-distancing */
  bool conserve_volume;   /* shift phi to keep the water volume */
  bool local_volume;      /* the volume correction's local step first */
  bool thin_film;         /* films under an element: surface kinematics, wall shear */
  double volume0;         /* [m^3] (per m in 2D) water volume to keep */
  breach_idx n_active;
  breach_idx *active;     /* wet nodes */
  breach_idx n_band;
  breach_idx *band;       /* wet nodes, then layer 1, 2, ... */
  int *layer;             /* 0 wet, k dry layer k, -1 inactive */
  double *p0, *phik, *phir, *lsproj, *lstau, *dist, *ptarget;
  double *ls_edge;        /* 3 nnz: a.g_ij, a.g_ji, a.L_ij a of a step */
  unsigned char *known, *mark;
  breach_idx *cut_elems;  /* n_elems: elements a volume shift can cut */
  double *vol_el;         /* n_elems: [m^d] pore water per element */
  double *vc_weight;      /* n: weight of the volume correction per node */
  double *vc_err;         /* n: local volume error share per node [m^d] */
  double *vc_sens;        /* n: -dV/dphi share per node [m^(d-1)] */
  breach_idx *vc_nodes;   /* n: the nodes of cut_elems */
  unsigned char *vc_mark; /* n: zero between corrections */
  bool vc_moved;          /* the last correction found a moving surface */
  long *set_time, *eval_time; /* n: re-distancing clocks (see surface.c) */
  breach_idx *queue;

  /* porous nodes: batched law evaluation */
  breach_idx n_porous;
  breach_idx *porous;
  double *por_n, *por_d, *por_s, *por_sec;

  /* work arrays */
  double *u0, *uk, *acc, *rhs;   /* n * dim */
  double *pic, *pip;             /* n * dim: projections a.grad U, grad p */
  double *alpha;                 /* n: porous coefficient per unit mass */
  double *tauc, *taup;           /* n: stabilisation [s] */
  double *dp, *b;                /* n: pressure increment, right-hand side */
  unsigned char *dfix;           /* n: Dirichlet rows of the Poisson problem */
  breach_idx n_free;
  breach_idx *free_rows;         /* the other rows, ascending */
  breach_idx *all_rows;          /* 0, 1, ..., n - 1 */
  struct breach_csr *A;
  breach_solver *solver;
  double *dp_last;               /* n: last pressure increment */
  bool factored;                 /* the solver holds a factorisation */
  double *a_factored;            /* nnz: the matrix it factorised, kept
                                    for checkpoints (the factor is state:
                                    the preconditioner of later steps) */
  /* the pressure solver's state as the last accepted step left it, which
   * a rejected attempt goes back to */
  double *a_accepted;            /* nnz: a_factored */
  double *dp_accepted;           /* n: dp_last */
  bool factored_accepted;
  long factor_epoch, factor_epoch_accepted; /* factorisations so far */
  int refactor_iterations;       /* CG iterations before refactorising */
  double cg_tol;                 /* [1] relative residual of the CG */
  double *cg_r, *cg_z, *cg_p, *cg_q; /* n: CG vectors */
  /* the Jacobi iterations' free block of A, compact (rows and columns
   * renumbered 0 .. n_free - 1 in the order of free_rows), rebuilt each
   * solve; its solution, right-hand side and diagonal */
  breach_idx *jc_ptr, *jc_col;   /* n + 1, nnz */
  double *jc_val;                /* nnz */
  breach_idx *jc_pos;            /* n: a free row's compact index */
  breach_idx *jc_dpos;           /* n: a compact row's diagonal entry */
  double *jc_x, *jc_b, *jc_diag, *jc_rd; /* n */
  enum fluid_pressure_solver pressure_choice; /* the parameter (may be auto) */
  struct fluid_solver_counts counts[FLUID_PRESSURE_KINDS];
  struct fluid_amg *amg;         /* created on the first multigrid step */
  double time_amg_start;         /* [s] its creation (MPI, hypre) */
  /* the wet set's history for the automatic choice: the Dirichlet rows
   * at the start of the current window of accepted steps, and how many
   * rows differed between the start and the end of the last full window
   * (-1: none yet) */
  unsigned char *dfix_window;    /* n */
  long window_steps;             /* accepted steps into the window */
  long wet_moved;                /* [rows] over the last full window */
  long wet_moved_total, windows; /* their sum and count */

  /* consistent boundary flux (bc.c): the pressure rows before the
   * Dirichlet conditions, and the face integrals of N_i u.n */
  double *a_full;          /* A->row_ptr[n] values (the pfixed rows) */
  double *b_full;          /* n (the pfixed rows) */
  double *bface_flux;      /* n [m^d/s] */
  unsigned char *bface_closed; /* n_bfaces: a wall face with no open node */
  unsigned char *node_open;    /* n: on an open face (bc.c: close_walls) */
  /* discharge inlets (bc.c: fluid_bc_discharge): the normal velocity at
   * a group's nodes is set each step so that the flux counted through the
   * wet part of its faces and of the wall faces beside it is the discharge */
  struct fluid_inlet {
    double q;                     /* [m^d/s] discharge (per width in 2D) */
    double normal[FLUID_MAX_DIM]; /* mean outward normal of the group */
  } inlets[FLUID_MAX_INLETS];
  int n_inlets;
  int *inlet_of;           /* n: the discharge group of a node, -1 none */
  breach_idx *inlet_faces, n_inlet_faces; /* open faces with a discharge node */
  breach_idx *inlet_nodes, n_inlet_nodes; /* the discharges' nodes */
  double flux_in, flux_out; /* [m^d/s] of the last step (consistent) */
  double rate_in, rate_out; /* [m^d/s] of the last accepted step */

  /* volume ledger: cumulative boundary volumes, series per accepted step */
  breach_series *ledger;
  double dt_last;          /* [s] step of the last advance */
  double inflow, outflow;  /* [m^d] since the start */
  double stored0;          /* [m^d] pore water at the start */

  breach_timer *t_mom, *t_pres, *t_ls, *t_redist, *t_extra, *t_vol;
  long steps, rejected;
};

/* Edge operators, lumped mass and element sizes of the mesh (once). */
int fluid_edges_build(struct fluid *f);
void fluid_edges_free(struct fluid_edges *e);

/* Wet list, band and layers from phi. */
void fluid_layers(struct fluid *f, const double *phi);
/* Velocity u, pressure p and its gradient gp (given on the wet nodes)
 * extrapolated over the band layers; zero outside the band. */
void fluid_extrapolate(struct fluid *f, const double *phi, double *u,
                       double *p, double *gp);
/* phi from phi0 convected over dt with the pore velocity of u (RK4, OSS),
 * on the band. */
void fluid_levelset_convect(struct fluid *f, const double *u,
                            const double *phi0, double *phi, double dt);
/* Factorise the pressure matrix A with its current values and keep them
 * (a_factored) for checkpoints; factorise the kept values again after a
 * load, so that a restarted run preconditions with the same factor. */
int fluid_factor(struct fluid *f);
int fluid_factor_restore(struct fluid *f);
/* Keep the pressure solver's state at an accepted step; go back to it
 * after a rejected attempt. */
void fluid_solver_accept(struct fluid *f);
/* An accepted step's wet set (its Dirichlet rows) into the history of
 * the automatic choice (before fluid_solver_accept). */
void fluid_solver_record(struct fluid *f);
int fluid_solver_rollback(struct fluid *f);
/* The pressure solver's state in a checkpoint, and back (the wet-set
 * history and the multigrid hierarchy's matrix). */
int fluid_solver_save(const struct fluid *f, breach_checkpoint *cp);
int fluid_solver_load(struct fluid *f, breach_checkpoint *cp);
/* The end-of-run lines of the pressure solver. */
void fluid_solver_report(const struct fluid *f);

/* Algebraic multigrid (amg.c) over the free rows of the pattern A: a
 * hierarchy built by setup from A's values and its Dirichlet rows
 * `fixed`, applied as one V-cycle z = M^-1 r on the rows `rows` (the
 * free rows now; those outside the hierarchy's get the diagonal, diag[i]
 * the position of A(i, i)); stale when the solves since the setup (as
 * reported by solved) lost FLUID_AMG_SETUP_ITERATIONS iterations. */
int fluid_amg_create(breach_ctx *ctx, const char *name,
                     const struct breach_csr *A, int dim,
                     struct fluid_amg **amg);
void fluid_amg_destroy(struct fluid_amg **amg);
bool fluid_amg_stale(const struct fluid_amg *g);
int fluid_amg_setup(struct fluid_amg *g, const struct breach_csr *A,
                    const unsigned char *fixed);
void fluid_amg_solved(struct fluid_amg *g, int iterations);
int fluid_amg_apply(struct fluid_amg *g, const double *r, double *z,
                    const unsigned char *fixed, const breach_idx *rows,
                    breach_idx nr, const breach_idx *diag);
void fluid_amg_accept(struct fluid_amg *g);
int fluid_amg_rollback(struct fluid_amg *g);
bool fluid_amg_ready(const struct fluid_amg *g);
/* Drop the hierarchy (a checkpoint without one). */
void fluid_amg_forget(struct fluid_amg *g);
int fluid_amg_save(const struct fluid_amg *g, breach_checkpoint *cp);
int fluid_amg_load(struct fluid_amg *g, breach_checkpoint *cp);
void fluid_amg_get_stats(const struct fluid_amg *g,
                         struct fluid_amg_stats *stats);
/* Re-distance phi keeping its sign. */
void fluid_redistance(struct fluid *f, double *phi);
/* [1] fraction of a simplex where the linear function with vertex values
 * v (nv of them) is negative, exact. */
double fluid_negative_fraction(const double *v, int nv);
/* [1] int_e N_i chi(phi < 0) / |e| for the linear function with vertex
 * values v (nv of them): the share of vertex i in the element's water,
 * exact; 1/nv for a wet element, and the shares sum to the fraction. */
double fluid_negative_moment(const double *v, int nv, int i);
/* [m^d] pore water volume: porosity times the volume where phi < 0. */
double fluid_water_volume(const struct fluid *f, const double *phi);
/* [m^d/s] flux_in and flux_out of the step just taken through the wet
 * nodes of velocity and pressure boundaries, consistent with the discrete
 * continuity equation: at node i, int N_i u*.n over the boundary faces
 * minus the residual of the node's pressure row before its Dirichlet
 * condition (zero where continuity is enforced).  ustar is the predicted
 * velocity the pressure step corrected (docs/theory-fluid.md). */
void fluid_boundary_flux(struct fluid *f, const double *ustar);
/* Impose the reservoirs' and inlets' surfaces on phi: phi = y - level
 * where the water enters through a face with a level, and at most y -
 * level elsewhere on it (the face is wet below the level; above it a
 * seepage face may form). */
void fluid_bc_level_set(const struct fluid *f, const double *u, double *phi);

/* w[c * d + e] = int_F N_c N_e chi(phi < 0) / |F| over a face of d nodes
 * with level-set values ph (exact for the linear phi). */
void fluid_face_water_mass(int d, const double *ph, double *w);
/* Local volume correction: in every element the surface crossed this step
 * (phi_old to phi), the water the level set gained against what the
 * velocity u carried in through the element's faces over dt is taken out
 * by shifting phi at the element's nodes (docs/theory-fluid.md, "Volume
 * correction"). */
void fluid_volume_local(struct fluid *f, const double *u,
                        const double *phi_old, double *phi, double dt);
/* Shift phi by a constant so that the pore water volume is `target`. */
void fluid_volume_correct(struct fluid *f, const double *u, double *phi,
                          double target);

/* Read `initial` into phi and a hydrostatic first pressure. */
int fluid_initial_read(struct fluid *f, const breach_snode *node);

/* Read the `boundaries` tree and fill the per-node conditions. */
int fluid_bc_read(struct fluid *f, const breach_snode *list);
/* The discharge inlets' velocities from the wet part of their faces
 * under phi (after fluid_layers on it), so that the counted inflow is the
 * discharge; a group with no wet face keeps its last velocity. */
void fluid_bc_discharge(struct fluid *f, const double *phi);
/* The discharges' velocities on their nodes of u, wet or dry. */
void fluid_bc_inlets(const struct fluid *f, double *u);
/* Impose the velocity conditions on u (n * dim) at the nodes of `list`. */
void fluid_bc_apply(const struct fluid *f, double *u);
/* The slip conditions on the dry band's wall nodes of u that are not open
 * (their extrapolated velocity would carry water through the wall where
 * the surface meets it) or beside an inlet, and a discharge's velocity on
 * its dry nodes. */
void fluid_bc_apply_dry(const struct fluid *f, double *u);

/* Read `materials` into the porosity and diameter fields. */
int fluid_materials_read(struct fluid *f, const breach_snode *list);

/* One fractional step from slot 1 to slot 0 of the fields. */
int fluid_step(struct fluid *f, double t, double dt);
/* [s] largest stable step for the velocity u at CFL number cfl. */
double fluid_dt_limit(const struct fluid *f, const double *u, double cfl);

/* The convective edge coefficients of node pair k (row i of the node
 * graph) for the convecting velocity a: a . G_ij, a . G_ji and a . L_ij a,
 * shared by the momentum and the level set; d is a compile-time constant
 * where the callers are specialised by dimension. */
static inline void fluid_edge_coefficients(const struct fluid *f, int d,
                                           breach_idx k, const double *a,
                                           double *ag, double *agt,
                                           double *ala)
{
  const double *g = f->e.gij + (size_t)k * (size_t)d;
  const double *gt = f->e.gji + (size_t)k * (size_t)d;
  const double *L = f->e.lap + (size_t)k * (size_t)(d * d);
  double s = 0, st = 0, sl = 0;
  for (int b = 0; b < d; b++) {
    s += a[b] * g[b];
    st += a[b] * gt[b];
    for (int c = 0; c < d; c++) sl += a[b] * L[b * d + c] * a[c];
  }
  *ag = s;
  *agt = st;
  *ala = sl;
}

#endif
