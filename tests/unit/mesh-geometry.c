/* Meshes from the scene: polygons and boxes meshed through gmsh (area and
 * volume of the mesh equal the geometry's, boundary groups present, shared
 * edges conforming), mesh files relative to the scene, and the bad-geometry
 * messages with their scene locations. */
#include "mesh.h"
#include "scene.h"
#include "test.h"

#include <string.h>

/* Parse `yaml` and mesh its top-level `mesh` section. */
static int from_yaml(breach_ctx *ctx, const char *yaml, const char *dir,
                     struct breach_mesh **mesh)
{
  breach_scene *scene = NULL;
  *mesh = NULL;
  int rc = breach_scene_parse(ctx, "scene.yaml", yaml, strlen(yaml), &scene);
  if (rc == BREACH_OK)
    rc = breach_mesh_from_scene(ctx, breach_snode_get(breach_scene_root(scene), "mesh"),
                                dir, mesh);
  breach_scene_destroy(&scene);
  return rc;
}

static double region_area(const struct breach_mesh *m, int tag)
{
  double a = 0;
  for (breach_idx e = 0; e < m->n_elems; e++)
    if (tag < 0 || m->elem_region[e] == tag) a += m->elem_volume[e];
  return a;
}

static double boundary_area(const struct breach_mesh *m, int tag)
{
  double a = 0;
  for (breach_idx f = 0; f < m->n_bfaces; f++)
    if (m->bface_tag[f] == tag) a += m->bface_area[f];
  return a;
}

static void test_polygons(breach_ctx *ctx)
{
  /* a dam-like trapezoid on a rectangular foundation, sharing the edge
   * (0,0)-(3,0) split at (1.5,0) in both; the second polygon is given
   * clockwise */
  static const char yaml[] =
      "mesh:\n"
      "  geometry:\n"
      "    dim: 2\n"
      "    size: 0.2\n"
      "    polygons:\n"
      "      - region: rockfill\n"
      "        points: [[0, 0], [1.5, 0], [3, 0], [1.8, 1.0], [1.2, 1.0]]\n"
      "        size: 0.1\n"
      "      - region: foundation\n"
      "        points: [[0, 0], [1.5, 0], [3, 0], [3, -1], [0, -1]]\n"
      "    boundaries:\n"
      "      - name: floor\n"
      "        from: [0, -1]\n"
      "        to: [3, -1]\n"
      "      - name: crest\n"
      "        from: [1.8, 1.0]\n"
      "        to: [1.2, 1.0]\n";
  struct breach_mesh *m;
  T_OK(ctx, from_yaml(ctx, yaml, ".", &m));
  if (!m) return;
  int rock = breach_mesh_group_tag(m, "rockfill", 2);
  int found = breach_mesh_group_tag(m, "foundation", 2);
  int floor = breach_mesh_group_tag(m, "floor", 1);
  int crest = breach_mesh_group_tag(m, "crest", 1);
  T_CHECK(rock > 0 && found > 0 && floor > 0 && crest > 0);
  T_CLOSE(region_area(m, rock), 0.5 * (3 + 0.6) * 1.0, 1e-12);
  T_CLOSE(region_area(m, found), 3.0, 1e-12);
  T_CLOSE(boundary_area(m, floor), 3.0, 1e-12);
  T_CLOSE(boundary_area(m, crest), 0.6, 1e-12);
  for (breach_idx f = 0; f < m->n_bfaces; f++)
    if (m->bface_tag[f] == floor) T_CLOSE(m->bface_normal[2 * f + 1], -1.0, 1e-12);
  /* conforming: the outline is the only boundary (no slit along y = 0) */
  double perimeter = 0;
  for (breach_idx f = 0; f < m->n_bfaces; f++) perimeter += m->bface_area[f];
  double side = hypot(1.2, 1.0);
  T_CLOSE(perimeter, 3 + 1 + 1 + 2 * side + 0.6, 1e-12);
  /* the finer polygon has the smaller elements */
  double hr = 0, hf = 0;
  int nr = 0, nf = 0;
  for (breach_idx e = 0; e < m->n_elems; e++) {
    if (m->elem_region[e] == rock) hr += m->elem_hmin[e], nr++;
    else hf += m->elem_hmin[e], nf++;
  }
  T_CHECK(nr > 0 && nf > 0 && hr / nr < hf / nf);
  breach_mesh_destroy(&m);
}

static void test_boxes(breach_ctx *ctx)
{
  static const char yaml[] =
      "mesh:\n"
      "  geometry:\n"
      "    dim: 3\n"
      "    size: 0.5\n"
      "    boxes:\n"
      "      - {region: tank, min: [0, 0, 0], max: [1, 1, 1]}\n"
      "      - {region: dam, min: [1, 0, 0], max: [2, 1, 0.5], size: 0.25}\n"
      "    boundaries:\n"
      "      - {name: bottom, plane: {point: [0, 0, 0], normal: [0, 0, 1]}}\n"
      "      - {name: outlet, plane: {point: [2, 0, 0], normal: [1, 0, 0]}}\n";
  struct breach_mesh *m;
  T_OK(ctx, from_yaml(ctx, yaml, ".", &m));
  if (!m) return;
  T_CHECK(m->dim == 3);
  T_CLOSE(region_area(m, breach_mesh_group_tag(m, "tank", 3)), 1.0, 1e-12);
  T_CLOSE(region_area(m, breach_mesh_group_tag(m, "dam", 3)), 0.5, 1e-12);
  T_CLOSE(boundary_area(m, breach_mesh_group_tag(m, "bottom", 2)), 2.0, 1e-12);
  T_CLOSE(boundary_area(m, breach_mesh_group_tag(m, "outlet", 2)), 0.5, 1e-12);
  /* the shared face is inside: outer area only */
  double area = 0;
  for (breach_idx f = 0; f < m->n_bfaces; f++) area += m->bface_area[f];
  T_CLOSE(area, 6.0 + 4.0 - 2 * 0.5, 1e-12);
  breach_mesh_destroy(&m);
}

static void test_file(breach_ctx *ctx)
{
  struct breach_mesh *m;
  T_OK(ctx, from_yaml(ctx, "mesh: {file: mesh/square.mdpa}\n", t_data(""), &m));
  T_CHECK(m && m->n_elems == 8);
  breach_mesh_destroy(&m);
  T_ERR(ctx, from_yaml(ctx, "mesh: {file: nowhere.msh}\n", "/nonexistent", &m),
        BREACH_ERR_IO, "scene.yaml:1:14: cannot open mesh '/nonexistent/nowhere.msh'");
  T_ERR(ctx, from_yaml(ctx, "mesh: {file: a.msh, reorient: maybe}\n", ".", &m),
        BREACH_ERR_INPUT, "expected true or false");
  T_ERR(ctx, from_yaml(ctx, "mesh: {fiel: a.msh}\n", ".", &m), BREACH_ERR_INPUT,
        "unknown key 'fiel'");
  T_ERR(ctx, from_yaml(ctx, "mesh: {}\n", ".", &m), BREACH_ERR_INPUT,
        "mesh needs either 'file' or 'geometry'");
}

static void expect_bad(breach_ctx *ctx, const char *polygons, const char *needle)
{
  char yaml[1024];
  snprintf(yaml, sizeof yaml, "mesh:\n  geometry:\n    dim: 2\n    size: 0.5\n%s", polygons);
  struct breach_mesh *m;
  T_ERR(ctx, from_yaml(ctx, yaml, ".", &m), BREACH_ERR_INPUT, needle);
  T_CHECK(m == NULL);
}

static void test_bad_geometry(breach_ctx *ctx)
{
  expect_bad(ctx, "    polygons:\n      - {region: a, points: [[0, 0], [1, 0]]}\n",
             "scene.yaml:6:9: polygon 1 has 2 distinct points; at least 3 are needed");
  expect_bad(ctx, "    polygons:\n      - {region: a, points: [[0, 0], [2, 2], [2, 0], [0, 1]]}\n",
             "scene.yaml:6:9: polygon 1 intersects itself (edges 1 and 3)");
  expect_bad(ctx, "    polygons:\n      - {region: a, size: 0, points: [[0, 0], [1, 0], [0, 1]]}\n",
             "scene.yaml:6:27: mesh size must be positive, got 0");
  expect_bad(ctx, "    polygons:\n      - {region: a, points: [[0, 0], [1, 0], [0, 1]]}\n"
             "    boundaries:\n      - {name: top, from: [0, 2], to: [1, 2]}\n",
             "scene.yaml:8:9: boundary 'top': no outer edge of the polygons lies on "
             "the segment from (0, 2) to (1, 2)");
  expect_bad(ctx, "    polygons:\n      - {region: a, points: [[0, 0], [2, 0], [0, 2]]}\n"
             "      - {region: b, points: [[1, 0], [2, -1], [2, 0]]}\n",
             "polygons must share whole edges");
  expect_bad(ctx, "    polygons:\n      - {region: a, pts: [[0, 0], [1, 0], [0, 1]]}\n",
             "unknown key 'pts'");
  expect_bad(ctx, "    polygons:\n      - {points: [[0, 0], [1, 0], [0, 1]]}\n",
             "a polygon needs 'region'");
  expect_bad(ctx, "    polygons:\n      - {region: a, points: [[0, 0], [1, 0, 2], [0, 1]]}\n",
             "expected a point of 2 coordinates, got 3");
  expect_bad(ctx, "    boxes: []\n", "a 2D geometry is a list 'polygons'");
  struct breach_mesh *m;
  T_ERR(ctx, from_yaml(ctx, "mesh:\n  geometry:\n    dim: 3\n    size: 1\n    boxes:\n"
                            "      - {region: t, min: [0, 0, 0], max: [1, 1, 1]}\n"
                            "    boundaries:\n"
                            "      - {name: b, plane: {point: [0, 0, 5], normal: [0, 0, 1]}}\n",
                       ".", &m),
        BREACH_ERR_INPUT, "scene.yaml:8:9: boundary 'b': no outer face");
  T_ERR(ctx, from_yaml(ctx, "mesh:\n  geometry:\n    dim: 3\n    size: 1\n    boxes:\n"
                            "      - {region: t, min: [0, 0, 0], max: [1, 0, 1]}\n", ".", &m),
        BREACH_ERR_INPUT, "box 1: max must exceed min");
}

int main(void)
{
  breach_ctx *ctx = t_ctx();
  test_polygons(ctx);
  test_boxes(ctx);
  test_file(ctx);
  test_bad_geometry(ctx);
  breach_ctx_destroy(&ctx);
  return t_done("mesh-geometry");
}
