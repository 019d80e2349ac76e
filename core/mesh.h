/* Mesh creation, readers and derived topology.  Private to the kernel;
 * plugins see struct breach_mesh in <breach/plugin.h>. */
#ifndef BREACH_CORE_MESH_H
#define BREACH_CORE_MESH_H

#include <breach/plugin.h>

/* Allocate a mesh with coordinates, connectivity and region arrays (zeroed);
 * faces and groups are added by the caller. */
int breach_mesh_create(breach_ctx *ctx, int dim, breach_idx n_nodes,
                       breach_idx n_elems, struct breach_mesh **mesh);
void breach_mesh_destroy(struct breach_mesh **mesh);

/* Read a mesh file, by extension: Gmsh .msh 4.1 (ASCII or binary) or Kratos
 * .mdpa.  Runs breach_mesh_finish. */
int breach_mesh_load(breach_ctx *ctx, const char *path,
                     struct breach_mesh **mesh);
int breach_mesh_read_msh(breach_ctx *ctx, const char *path,
                         struct breach_mesh **mesh);
int breach_mesh_read_mdpa(breach_ctx *ctx, const char *path,
                          struct breach_mesh **mesh);
/* Mesh the scene's `mesh.geometry` (polygons with region tags and sizes, or
 * boxes in 3D) with the Gmsh C API.  Runs breach_mesh_finish. */
int breach_mesh_from_geometry(breach_ctx *ctx, const breach_snode *geometry,
                              struct breach_mesh **mesh);
/* The scene's `mesh` section: file (relative to base_dir) or geometry. */
int breach_mesh_from_scene(breach_ctx *ctx, const breach_snode *mesh_node,
                           const char *base_dir, struct breach_mesh **mesh);

/* Check elements (inverted or degenerate: error naming the element and its
 * nodes), then build the derived topology and the point-location bins. */
int breach_mesh_finish(breach_ctx *ctx, struct breach_mesh *mesh);

struct breach_mesh_quality {
  double min_angle_deg;    /* smallest interior (2D) or dihedral (3D) angle */
  double max_angle_deg;
  double min_volume;       /* [m^dim] */
  double max_volume;
  double min_h, max_h;     /* [m] smallest / largest element height */
  breach_idx worst_elem;   /* element with the smallest angle */
};
void breach_mesh_quality(const struct breach_mesh *mesh,
                         struct breach_mesh_quality *q);
/* Log a one-paragraph summary: counts, groups, quality. */
void breach_mesh_report(breach_ctx *ctx, const struct breach_mesh *mesh);
/* Bytes held by the mesh and its topology. */
size_t breach_mesh_bytes(const struct breach_mesh *mesh);

#endif
