/* Kratos .mdpa reader: the committed 2D square (sub-model parts of
 * elements, conditions and nodes only, nested parts, skipped blocks), a 3D
 * cube written here, and the bad-input paths with their messages. */
#include "mesh.h"
#include "test.h"

#include <stdlib.h>
#include <string.h>

static char *square_text;
static size_t square_len;

/* The committed square with `from` replaced by `to` (first occurrence). */
static char *edited(const char *from, const char *to)
{
  const char *at = strstr(square_text, from);
  if (!at) {
    fprintf(stderr, "'%s' not in square.mdpa\n", from);
    exit(2);
  }
  size_t pre = (size_t)(at - square_text);
  char *s = malloc(square_len + strlen(to) + 1);
  memcpy(s, square_text, pre);
  strcpy(s + pre, to);
  strcat(s, at + strlen(from));
  return s;
}

static void expect_error(breach_ctx *ctx, const char *from, const char *to,
                         const char *needle)
{
  char *text = edited(from, to);
  struct breach_mesh *m = NULL;
  T_ERR(ctx, breach_mesh_parse_mdpa(ctx, "sq.mdpa", text, strlen(text), NULL, &m),
        BREACH_ERR_INPUT, needle);
  T_CHECK(m == NULL);
  free(text);
}

static double tagged_length(const struct breach_mesh *m, int tag, double nx, double ny)
{
  double len = 0;
  for (breach_idx f = 0; f < m->n_bfaces; f++) {
    if (m->bface_tag[f] != tag) continue;
    len += m->bface_area[f];
    T_CLOSE(m->bface_normal[2 * f], nx, 1e-15);
    T_CLOSE(m->bface_normal[2 * f + 1], ny, 1e-15);
  }
  return len;
}

static void test_square(breach_ctx *ctx)
{
  struct breach_mesh *m = NULL;
  T_OK(ctx, breach_mesh_load(ctx, t_data("mesh/square.mdpa"), &m));
  if (!m) return;
  T_CHECK(m->dim == 2 && m->n_nodes == 9 && m->n_elems == 8);
  int fluid = breach_mesh_group_tag(m, "Parts_fluid", 2);
  int core = breach_mesh_group_tag(m, "Parts_fluid.core", 2);
  int bottom = breach_mesh_group_tag(m, "bottom", 1);
  int inlet = breach_mesh_group_tag(m, "inlet", 1);
  T_CHECK(fluid > 0 && core > 0 && bottom > 0 && inlet > 0);
  T_CHECK(breach_mesh_group_tag(m, "inlet", 2) == -1);
  for (breach_idx e = 0; e < 6; e++) T_CHECK(m->elem_region[e] == fluid);
  T_CHECK(m->elem_region[6] == core && m->elem_region[7] == core);
  T_CLOSE(tagged_length(m, bottom, 0, -1), 2.0, 1e-15);
  T_CLOSE(tagged_length(m, inlet, -1, 0), 2.0, 1e-15);
  T_CHECK(m->n_faces == 4); /* two conditions and two faces of the node set */
  breach_mesh_report(ctx, m);
  breach_mesh_destroy(&m);
}

static void test_cube(breach_ctx *ctx)
{
  /* the unit cube's six tetrahedra (diagonal 1-8), the floor as conditions */
  static const char text[] =
      "Begin Nodes\n"
      " 1 0 0 0\n 2 1 0 0\n 3 0 1 0\n 4 1 1 0\n"
      " 5 0 0 1\n 6 1 0 1\n 7 0 1 1\n 8 1 1 1\n"
      "End Nodes\n"
      "Begin Elements FluidElement3D4N\n"
      " 1 0 1 2 4 8\n 2 0 2 1 6 8\n 3 0 1 3 4 8\n"
      " 4 0 1 3 7 8\n 5 0 1 5 6 8\n 6 0 5 1 7 8\n"
      "End Elements\n"
      "Begin Conditions SurfaceCondition3D3N\n"
      " 1 0 1 2 4\n 2 0 1 4 3\n"
      "End Conditions\n"
      "Begin SubModelPart floor\n"
      " Begin SubModelPartConditions\n 1\n 2\n End SubModelPartConditions\n"
      "End SubModelPart\n";
  struct breach_mesh *m = NULL;
  struct breach_mesh_options flip = {.reorient = true};
  T_OK(ctx, breach_mesh_parse_mdpa(ctx, "cube.mdpa", text, sizeof text - 1, &flip, &m));
  if (!m) return;
  T_CHECK(m->dim == 3 && m->n_elems == 6 && m->n_bfaces == 12);
  int floor = breach_mesh_group_tag(m, "floor", 2);
  double area = 0, vol = 0;
  for (breach_idx f = 0; f < m->n_bfaces; f++)
    if (m->bface_tag[f] == floor) {
      area += m->bface_area[f];
      T_CLOSE(m->bface_normal[3 * f + 2], -1.0, 1e-15);
    }
  for (breach_idx e = 0; e < m->n_elems; e++) vol += m->elem_volume[e];
  T_CLOSE(area, 1.0, 1e-15);
  T_CLOSE(vol, 1.0, 1e-15);
  breach_mesh_destroy(&m);
  T_ERR(ctx, breach_mesh_parse_mdpa(ctx, "cube.mdpa", text, sizeof text - 1, NULL, &m),
        BREACH_ERR_INPUT, "cube.mdpa: element 3 (nodes 1 3 4 8) is inverted");
}

static void test_bad_input(breach_ctx *ctx)
{
  expect_error(ctx, "    3 0 20 30 60", "    3 0 20 30 99",
               "sq.mdpa:30: Elements: element 3 references unknown node 99");
  expect_error(ctx, "    40   0.0   1.0", "    40   0.0   one",
               "sq.mdpa:19: Nodes: expected a number (coordinate), got 'one'");
  expect_error(ctx, "    40   0.0   1.0   0.0", "    40   0.0   1.0",
               "sq.mdpa:19: Nodes: expected 'id x y z', got 3 values");
  expect_error(ctx, "    40   0.0", "    30   0.0", "Nodes: node 30 is defined twice");
  expect_error(ctx, "Element2D3N", "Element2D4N", "sq.mdpa:27: Elements: "
               "'Element2D4N' (2D, 4 nodes) is not supported");
  expect_error(ctx, "Element2D3N", "Element", "cannot tell the geometry of 'Element'");
  expect_error(ctx, "            7\n", "            77\n",
               "sub-model part 'Parts_fluid.core' lists unknown element 77");
  expect_error(ctx, "        101\n", "        111\n",
               "sub-model part 'bottom' lists unknown condition 111");
  expect_error(ctx, "        40\n        70\n", "        40\n        -70\n",
               "expected a non-negative integer (id), got '-70'");
  expect_error(ctx, "Begin Nodes", "Nodes", "sq.mdpa:15: expected a 'Begin <block>' line");
  expect_error(ctx, "Begin Elements Element2D3N", "Begin Elements Triangle3D3N\nEnd "
               "Elements\nBegin Elements Element2D3N", "is not supported");
  expect_error(ctx, "    8 0 50 90 80", "    8 0 50 80 90", "element 8 (nodes 50 80 90) "
               "is inverted");
  expect_error(ctx, "    102 0 20 30", "    102 0 20 90", "tagged face 102 (nodes 20 90) "
               "is not a face of any element");

  /* truncated anywhere: a valid shorter file (cut between blocks) or one
   * line, never a crash */
  for (size_t cut = 0; cut < square_len; cut += 7) {
    struct breach_mesh *m = NULL;
    int rc = breach_mesh_parse_mdpa(ctx, "sq.mdpa", square_text, cut, NULL, &m);
    T_CHECK_MSG((rc == BREACH_OK && m) || (rc == BREACH_ERR_INPUT && !m),
                "cut at %zu: rc %d", cut, rc);
    T_CHECK(strchr(breach_error_message(ctx), '\n') == NULL);
    breach_error_clear(ctx);
    breach_mesh_destroy(&m);
  }
  struct breach_mesh *m = NULL;
  size_t at = (size_t)(strstr(square_text, "    50   1.0") - square_text);
  T_ERR(ctx, breach_mesh_parse_mdpa(ctx, "sq.mdpa", square_text, at, NULL, &m),
        BREACH_ERR_INPUT, "sq.mdpa: unexpected end of file in Begin Nodes "
        "(opened at line 15)");
  T_ERR(ctx, breach_mesh_parse_mdpa(ctx, "e.mdpa", "", 0, NULL, &m), BREACH_ERR_INPUT,
        "e.mdpa: no Elements block");
  T_ERR(ctx, breach_mesh_read_mdpa(ctx, "/nonexistent/d.mdpa", &m), BREACH_ERR_IO,
        "cannot open mesh '/nonexistent/d.mdpa': No such file or directory");
}

int main(void)
{
  breach_ctx *ctx = t_ctx();
  T_OK(ctx, breach_mesh_read_file(ctx, t_data("mesh/square.mdpa"), &square_text,
                                  &square_len));
  if (!square_text) return t_done("mesh-mdpa");
  test_square(ctx);
  test_cube(ctx);
  test_bad_input(ctx);
  free(square_text);
  breach_ctx_destroy(&ctx);
  return t_done("mesh-mdpa");
}
