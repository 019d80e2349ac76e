/* Gmsh .msh 4.1 reader: files written by gmsh (committed, and written here
 * through the gmsh C API in ASCII and binary), a hand-written file with
 * sparse node tags, and every bad-input path with its message. */
#define _GNU_SOURCE
#include "mesh.h"
#include "test.h"

#include <gmshc.h>
#include <stdlib.h>
#include <string.h>

/* Two triangles on the unit square with sparse node tags, the bottom side
 * tagged: line numbers in the error tests refer to this text. */
static const char two_triangles[] =
    "$MeshFormat\n"
    "4.1 0 8\n"
    "$EndMeshFormat\n"
    "$PhysicalNames\n"
    "2\n"
    "1 10 \"bottom\"\n"
    "2 20 \"water body\"\n"
    "$EndPhysicalNames\n"
    "$Entities\n"
    "0 1 1 0\n"
    "1 0 0 0 1 0 0 1 10 0\n"
    "1 0 0 0 1 1 0 1 20 0\n"
    "$EndEntities\n"
    "$Nodes\n"
    "1 4 10 40\n"
    "2 1 0 4\n"
    "10\n"
    "20\n"
    "30\n"
    "40\n"
    "0 0 0\n"
    "1 0 0\n"
    "1 1 0\n"
    "0 1 0\n"
    "$EndNodes\n"
    "$Elements\n"
    "2 3 1 3\n"
    "1 1 1 1\n"
    "1 10 20\n"
    "2 1 2 2\n"
    "2 10 20 30\n"
    "3 10 30 40\n"
    "$EndElements\n";

/* two_triangles with `from` replaced by `to` (first occurrence). */
static char *edited(const char *from, const char *to)
{
  const char *at = strstr(two_triangles, from);
  if (!at) {
    fprintf(stderr, "'%s' not in the template\n", from);
    exit(2);
  }
  size_t pre = (size_t)(at - two_triangles);
  char *s = malloc(sizeof two_triangles + strlen(to));
  memcpy(s, two_triangles, pre);
  strcpy(s + pre, to);
  strcat(s, at + strlen(from));
  return s;
}

static void expect_error(breach_ctx *ctx, const char *from, const char *to,
                         const char *needle)
{
  char *text = edited(from, to);
  struct breach_mesh *m = NULL;
  T_ERR(ctx, breach_mesh_parse_msh(ctx, "t.msh", text, strlen(text), NULL, &m),
        BREACH_ERR_INPUT, needle);
  T_CHECK(m == NULL);
  free(text);
}

static void test_hand_written(breach_ctx *ctx)
{
  struct breach_mesh *m = NULL;
  T_OK(ctx, breach_mesh_parse_msh(ctx, "t.msh", two_triangles,
                                  strlen(two_triangles), NULL, &m));
  if (!m) return;
  T_CHECK(m->dim == 2 && m->n_nodes == 4 && m->n_elems == 2);
  T_CHECK(m->n_faces == 1 && m->face_tag[0] == 10);
  T_CHECK(m->elem_region[0] == 20 && m->elem_region[1] == 20);
  T_CHECK(breach_mesh_group_tag(m, "bottom", 1) == 10);
  T_CHECK(breach_mesh_group_tag(m, "water body", -1) == 20);
  T_CHECK(breach_mesh_group_tag(m, "bottom", 2) == -1);
  T_CHECK(breach_mesh_group_tag(m, "air", -1) == -1);
  T_CLOSE(m->x[2 * 2], 1.0, 0);
  T_CLOSE(m->x[2 * 2 + 1], 1.0, 0);
  int tagged = 0;
  for (breach_idx f = 0; f < m->n_bfaces; f++)
    if (m->bface_tag[f] == 10) {
      tagged++;
      T_CLOSE(m->bface_normal[2 * f + 1], -1.0, 1e-15);
    }
  T_CHECK(tagged == 1);
  breach_mesh_destroy(&m);

  /* ignored: unknown sections, points; the closing section may be missing
   * its final newline */
  char *text = edited("$Nodes\n", "$Comments\nanything $Nodes\n$EndComments\n$Nodes\n");
  T_OK(ctx, breach_mesh_parse_msh(ctx, "t.msh", text, strlen(text) - 1, NULL, &m));
  T_CHECK(m && m->n_elems == 2);
  breach_mesh_destroy(&m);
  free(text);

  /* inverted elements are refused by default, flipped on request */
  text = edited("2 10 20 30\n", "2 20 10 30\n");
  T_ERR(ctx, breach_mesh_parse_msh(ctx, "t.msh", text, strlen(text), NULL, &m),
        BREACH_ERR_INPUT, "t.msh: element 2 (nodes 20 10 30) is inverted");
  struct breach_mesh_options flip = {.reorient = true};
  T_OK(ctx, breach_mesh_parse_msh(ctx, "t.msh", text, strlen(text), &flip, &m));
  T_CHECK(m && m->elem_volume[0] > 0);
  breach_mesh_destroy(&m);
  free(text);
}

static void test_bad_input(breach_ctx *ctx)
{
  expect_error(ctx, "4.1 0 8", "2.2 0 8",
               "t.msh:2: $MeshFormat: not a Gmsh 4.1 file (version 2.2; "
               "re-export with -format msh41)");
  expect_error(ctx, "4.1 0 8", "4.1 0 4", "data-size 4 is not supported");
  expect_error(ctx, "3 10 30 40", "3 10 30 910",
               "t.msh:32: $Elements: element 3 references unknown node 910");
  expect_error(ctx, "1 4 10 40", "1 99999999999 10 40",
               "t.msh:15: $Nodes: number of nodes 99999999999 is more than the "
               "rest of the file can hold");
  expect_error(ctx, "2 3 1 3", "2 300000000000000000 1 3", "number of elements");
  expect_error(ctx, "0 1 1 0", "0 1 18446744073709551615 0", "t.msh:10: $Entities");
  expect_error(ctx, "2 1 2 2", "2 1 3 2", "element type 3 (4-node quadrangle) "
               "is not supported");
  expect_error(ctx, "2 1 2 2", "2 1 77 2", "unknown element type 77");
  expect_error(ctx, "0 1 0\n$EndNodes", "0 1 0.5\n$EndNodes",
               "t.msh: node 40 has z = 0.5 but the mesh is 2D");
  expect_error(ctx, "3 10 30 40", "3 10 30 30", "element 3 (nodes 10 30 30) is "
               "degenerate (area 0 m^2)");
  expect_error(ctx, "30\n40\n", "30\n30\n", "$Nodes: node tag 30 appears twice");
  expect_error(ctx, "1 1 0\n0 1 0", "1 x 0\n0 1 0",
               "t.msh:23: $Nodes: expected a number (coordinate), got 'x'");
  expect_error(ctx, "$EndElements", "4 10 20 30\n$EndElements",
               "expected $EndElements, got '4'");
  expect_error(ctx, "$MeshFormat", "hello", "t.msh:1: not a Gmsh file");
  expect_error(ctx, "20 \"water body\"", "20 \"water", "unterminated name");
  expect_error(ctx, "2 3 1 3", "1 3 1 3",
               "t.msh:29: $Elements: element blocks hold 1 elements, the header "
               "announces 3");

  /* truncated anywhere: one line, never a crash */
  size_t len = strlen(two_triangles);
  for (size_t cut = 0; cut < len - 1; cut += 3) {
    struct breach_mesh *m = NULL;
    int rc = breach_mesh_parse_msh(ctx, "t.msh", two_triangles, cut, NULL, &m);
    T_CHECK_MSG(rc == BREACH_ERR_INPUT && !m, "cut at %zu: rc %d", cut, rc);
    T_CHECK(strchr(breach_error_message(ctx), '\n') == NULL);
    breach_error_clear(ctx);
  }
  struct breach_mesh *m = NULL;
  size_t at = (size_t)(strstr(two_triangles, "$EndNodes") - two_triangles);
  T_ERR(ctx, breach_mesh_parse_msh(ctx, "t.msh", two_triangles, at, NULL, &m),
        BREACH_ERR_INPUT, "t.msh: unexpected end of file in $Nodes");

  T_ERR(ctx, breach_mesh_load(ctx, "/nonexistent/x.msh", &m), BREACH_ERR_IO,
        "cannot open mesh '/nonexistent/x.msh': No such file or directory");
  T_ERR(ctx, breach_mesh_load(ctx, "mesh.vtk", &m), BREACH_ERR_INPUT,
        "mesh 'mesh.vtk': unknown format");
}

static void test_committed(breach_ctx *ctx)
{
  struct breach_mesh *m = NULL;
  T_OK(ctx, breach_mesh_load(ctx, t_data("mesh/square.msh"), &m));
  if (!m) return;
  double area = 0, bottom = 0, walls = 0;
  for (breach_idx e = 0; e < m->n_elems; e++) area += m->elem_volume[e];
  int tb = breach_mesh_group_tag(m, "bottom", 1), tw = breach_mesh_group_tag(m, "walls", 1);
  T_CHECK(tb == 1 && tw == 2 && breach_mesh_group_tag(m, "water", 2) == 5);
  for (breach_idx f = 0; f < m->n_bfaces; f++) {
    if (m->bface_tag[f] == tb) bottom += m->bface_area[f];
    if (m->bface_tag[f] == tw) walls += m->bface_area[f];
  }
  T_CLOSE(area, 1.0, 1e-12);
  T_CLOSE(bottom, 1.0, 1e-12);
  T_CLOSE(walls, 2.0, 1e-12);
  breach_mesh_report(ctx, m);
  breach_mesh_destroy(&m);

  T_OK(ctx, breach_mesh_load(ctx, t_data("mesh/box.msh"), &m));
  if (!m) return;
  T_CHECK(m->dim == 3);
  double vol = 0, floor = 0;
  for (breach_idx e = 0; e < m->n_elems; e++) {
    vol += m->elem_volume[e];
    T_CHECK(m->elem_region[e] == 3);
  }
  for (breach_idx f = 0; f < m->n_bfaces; f++)
    if (m->bface_tag[f] == 7) {
      floor += m->bface_area[f];
      T_CLOSE(m->bface_normal[3 * f + 2], -1.0, 1e-12);
    }
  T_CLOSE(vol, 1.0, 1e-12);
  T_CLOSE(floor, 1.0, 1e-12);
  breach_mesh_destroy(&m);
}

/* A square meshed by gmsh, written as ASCII and as binary: both read to the
 * same mesh; the binary file's corruptions give byte offsets. */
static void test_gmsh_written(breach_ctx *ctx)
{
  const char *dir = t_tmpdir();
  char ascii[4200], binary[4200];
  snprintf(ascii, sizeof ascii, "%s/sq-ascii.msh", dir);
  snprintf(binary, sizeof binary, "%s/sq-binary.msh", dir);
  int ierr = 0;
  gmshInitialize(0, NULL, 0, &ierr);
  gmshOptionSetNumber("General.Terminal", 0, &ierr);
  gmshModelAdd("sq", &ierr);
  int p[4], l[4];
  double xy[4][2] = {{0, 0}, {2, 0}, {2, 1}, {0, 1}};
  for (int i = 0; i < 4; i++) p[i] = gmshModelGeoAddPoint(xy[i][0], xy[i][1], 0, 0.1, -1, &ierr);
  for (int i = 0; i < 4; i++) l[i] = gmshModelGeoAddLine(p[i], p[(i + 1) % 4], -1, &ierr);
  int loop = gmshModelGeoAddCurveLoop(l, 4, -1, 0, &ierr);
  int s = gmshModelGeoAddPlaneSurface(&loop, 1, -1, &ierr);
  gmshModelGeoSynchronize(&ierr);
  gmshModelAddPhysicalGroup(2, &s, 1, 3, &ierr);
  gmshModelSetPhysicalName(2, 3, "fluid", &ierr);
  gmshModelAddPhysicalGroup(1, &l[3], 1, 4, &ierr);
  gmshModelSetPhysicalName(1, 4, "inlet", &ierr);
  gmshModelMeshGenerate(2, &ierr);
  gmshOptionSetNumber("Mesh.MshFileVersion", 4.1, &ierr);
  gmshOptionSetNumber("Mesh.Binary", 0, &ierr);
  gmshWrite(ascii, &ierr);
  gmshOptionSetNumber("Mesh.Binary", 1, &ierr);
  gmshWrite(binary, &ierr);
  gmshFinalize(&ierr);
  T_CHECK(ierr == 0);

  struct breach_mesh *a = NULL, *b = NULL;
  T_OK(ctx, breach_mesh_load(ctx, ascii, &a));
  T_OK(ctx, breach_mesh_load(ctx, binary, &b));
  if (!a || !b) {
    breach_mesh_destroy(&a);
    breach_mesh_destroy(&b);
    return;
  }
  T_CHECK(a->n_nodes == b->n_nodes && a->n_elems == b->n_elems && a->n_elems > 200);
  double dx = 0; /* gmsh writes ASCII with 16 digits, not always exact */
  for (breach_idx i = 0; i < 2 * a->n_nodes; i++) dx = fmax(dx, fabs(a->x[i] - b->x[i]));
  T_CHECK(dx < 1e-14);
  T_CHECK(memcmp(a->elem, b->elem, (size_t)a->n_elems * 3 * sizeof(breach_idx)) == 0);
  double area = 0, inlet = 0;
  for (breach_idx e = 0; e < b->n_elems; e++) area += b->elem_volume[e];
  for (breach_idx f = 0; f < b->n_bfaces; f++)
    if (b->bface_tag[f] == breach_mesh_group_tag(b, "inlet", 1)) {
      inlet += b->bface_area[f];
      T_CLOSE(b->bface_normal[2 * f], -1.0, 1e-12);
    }
  T_CLOSE(area, 2.0, 1e-12);
  T_CLOSE(inlet, 1.0, 1e-12);
  breach_mesh_destroy(&a);
  breach_mesh_destroy(&b);

  char *data;
  size_t len;
  T_OK(ctx, breach_mesh_read_file(ctx, binary, &data, &len));
  struct breach_mesh *m = NULL;
  /* the node count of the $Nodes header made absurd */
  char *nodes = memmem(data, len, "$Nodes\n", 7);
  T_CHECK(nodes != NULL);
  if (nodes) {
    uint64_t huge = (uint64_t)1 << 60, old;
    memcpy(&old, nodes + 7 + 8, 8);
    memcpy(nodes + 7 + 8, &huge, 8);
    T_ERR(ctx, breach_mesh_parse_msh(ctx, "b.msh", data, len, NULL, &m),
          BREACH_ERR_INPUT, "b.msh: byte ");
    T_ERR(ctx, breach_mesh_parse_msh(ctx, "b.msh", data, len, NULL, &m),
          BREACH_ERR_INPUT, "$Nodes: number of nodes 1152921504606846976 is "
          "more than the rest of the file can hold");
    memcpy(nodes + 7 + 8, &old, 8);
  }
  size_t cut = (size_t)((char *)memmem(data, len, "$EndNodes", 9) - data);
  T_ERR(ctx, breach_mesh_parse_msh(ctx, "b.msh", data, cut, NULL, &m),
        BREACH_ERR_INPUT, "b.msh: unexpected end of file in $Nodes");
  char *one = memmem(data, len, "4.1 1 8\n", 8);
  if (one) {
    memset(one + 8, 0x7f, 4);
    T_ERR(ctx, breach_mesh_parse_msh(ctx, "b.msh", data, len, NULL, &m),
          BREACH_ERR_INPUT, "bad endianness marker");
  }
  free(data);
}

int main(void)
{
  breach_ctx *ctx = t_ctx();
  test_hand_written(ctx);
  test_bad_input(ctx);
  test_committed(ctx);
  test_gmsh_written(ctx);
  breach_ctx_destroy(&ctx);
  return t_done("mesh-msh");
}
