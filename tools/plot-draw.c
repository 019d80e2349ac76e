/* Drawing helpers shared by the field images and the charts: colour maps,
 * tick placement, text, PNG output. */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "plot.h"

/* Viridis (van der Walt and Smith, matplotlib 1.5), the perceptually
 * uniform sequential map, sampled at nine equally spaced points in sRGB
 * bytes; linear interpolation between them stays within a few levels of
 * the full map. */
static const unsigned char viridis[][3] = {
  {68, 1, 84},    {72, 40, 120},  {62, 73, 137},  {49, 104, 142},
  {38, 130, 142}, {31, 158, 137}, {53, 183, 121}, {110, 206, 88},
  {253, 231, 37},
};
/* Cool-warm (Moreland, "Diverging color maps for scientific visualization",
 * 2009): blue to red through light grey, equal lightness at equal distance
 * from the middle, five points in sRGB bytes. */
static const unsigned char coolwarm[][3] = {
  {59, 76, 192}, {141, 176, 254}, {221, 221, 221}, {244, 154, 123},
  {180, 4, 38},
};
/* Grey shown for a value that is not a number. */
#define CMAP_NAN_GREY 0.5

int breach_cmap_parse(breach_ctx *ctx, const char *name, enum breach_cmap *map)
{
  static const char *const names[] = {"auto", "viridis", "coolwarm", "diverging"};
  static const enum breach_cmap maps[] = {BREACH_CMAP_AUTO, BREACH_CMAP_VIRIDIS,
                                          BREACH_CMAP_COOLWARM, BREACH_CMAP_COOLWARM};
  for (size_t i = 0; i < sizeof names / sizeof names[0]; i++)
    if (strcmp(name, names[i]) == 0) {
      *map = maps[i];
      return BREACH_OK;
    }
  const char *hint = breach_suggest(name, names, sizeof names / sizeof names[0]);
  return BREACH_ERROR(ctx, BREACH_ERR_INPUT, "--cmap: unknown colour map '%s' "
                      "(%s%s%sknown: viridis, coolwarm, diverging, auto)", name,
                      hint ? "did you mean '" : "", hint ? hint : "",
                      hint ? "'? " : "");
}

void breach_cmap_eval(enum breach_cmap map, double s, double rgb[3])
{
  if (!isfinite(s)) {
    rgb[0] = rgb[1] = rgb[2] = CMAP_NAN_GREY;
    return;
  }
  const unsigned char(*table)[3] = map == BREACH_CMAP_COOLWARM ? coolwarm : viridis;
  size_t n = map == BREACH_CMAP_COOLWARM ? sizeof coolwarm / sizeof coolwarm[0]
                                         : sizeof viridis / sizeof viridis[0];
  s = fmin(1.0, fmax(0.0, s));
  double u = s * (double)(n - 1);
  size_t k = (size_t)u;
  if (k >= n - 1) k = n - 2;
  double w = u - (double)k;
  for (int c = 0; c < 3; c++)
    rgb[c] = ((1 - w) * table[k][c] + w * table[k + 1][c]) / 255.0;
}

size_t breach_plot_ticks(double lo, double hi, size_t max, double *t)
{
  if (!(hi > lo) || max < 2) {
    if (max) t[0] = lo;
    return max ? 1 : 0;
  }
  /* the smallest 1, 2, 5 x 10^k spacing that gives at most `max` ticks */
  double raw = (hi - lo) / (double)(max - 1);
  double p = pow(10.0, floor(log10(raw)));
  static const double steps[] = {1, 2, 5, 10};
  double step = 10 * p;
  for (size_t i = 0; i < sizeof steps / sizeof steps[0]; i++)
    if (steps[i] * p >= raw) {
      step = steps[i] * p;
      break;
    }
  size_t n = 0;
  /* a tick within this fraction of a spacing outside the range counts as
   * inside: the ends of a range are often exact multiples up to rounding */
  const double edge = 1e-9;
  for (double k = ceil(lo / step - edge); n < max && k * step <= hi + edge * step; k++) {
    double v = k * step;
    t[n++] = fabs(v) < edge * step ? 0.0 : v;
  }
  return n;
}

void breach_plot_tick_label(double v, double step, char *buf, size_t size)
{
  double a = fmax(fabs(v), step);
  if (a >= 1e5 || a < 1e-3) {
    snprintf(buf, size, "%.2g", v);
    return;
  }
  int decimals = step >= 1 ? 0 : (int)ceil(-log10(step) - 1e-9);
  snprintf(buf, size, "%.*f", decimals, v);
}

void breach_plot_font(cairo_t *cr, double size_px, bool bold)
{
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL,
                         bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size_px);
}

void breach_plot_text(cairo_t *cr, double x, double y, double ax, double ay,
                      const char *text)
{
  cairo_text_extents_t e;
  cairo_font_extents_t fe;
  cairo_text_extents(cr, text, &e);
  cairo_font_extents(cr, &fe);
  /* the box is the advance width by the font's ascent, so that labels of a
   * column line up whatever their letters */
  double h = fe.ascent;
  cairo_move_to(cr, x - ax * e.x_advance, y - ay * h + h);
  cairo_show_text(cr, text);
}

int breach_plot_write_png(breach_ctx *ctx, cairo_surface_t *s, const char *path)
{
  cairo_status_t st = cairo_surface_write_to_png(s, path);
  BREACH_CHECK(st == CAIRO_STATUS_SUCCESS, ctx, BREACH_ERR_IO,
               "cannot write %s: %s", path,
               st == CAIRO_STATUS_WRITE_ERROR ? strerror(errno)
                                              : cairo_status_to_string(st));
  return BREACH_OK;
}

struct png_buffer {
  unsigned char *data;
  size_t size, cap;
};

static cairo_status_t png_append(void *user, const unsigned char *data,
                                 unsigned int length)
{
  struct png_buffer *b = user;
  if (b->size + length > b->cap) {
    size_t cap = b->cap ? 2 * b->cap : 65536;
    while (cap < b->size + length) cap *= 2;
    unsigned char *p = realloc(b->data, cap);
    if (!p) return CAIRO_STATUS_NO_MEMORY;
    b->data = p;
    b->cap = cap;
  }
  memcpy(b->data + b->size, data, length);
  b->size += length;
  return CAIRO_STATUS_SUCCESS;
}

int breach_plot_png_bytes(breach_ctx *ctx, cairo_surface_t *s,
                          unsigned char **data, size_t *size)
{
  struct png_buffer b = {0};
  cairo_status_t st = cairo_surface_write_to_png_stream(s, png_append, &b);
  if (st != CAIRO_STATUS_SUCCESS) {
    free(b.data);
    return BREACH_ERROR(ctx, st == CAIRO_STATUS_NO_MEMORY ? BREACH_ERR_NOMEM
                                                          : BREACH_ERR_EXTERNAL,
                        "cannot encode a PNG: %s", cairo_status_to_string(st));
  }
  *data = b.data;
  *size = b.size;
  return BREACH_OK;
}
