/* Units of scene values: parse unit expressions ("kg/m^3", "Pa s", "l/s",
 * "deg") into a dimension over (kg, m, s, rad) and a factor to SI, and
 * convert between two of them. */
#include "scene.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Base dimensions.  The angle is a dimension of its own so that a value in
 * degrees is never mistaken for a plain number or a slope. */
enum { DIM_MASS, DIM_LENGTH, DIM_TIME, DIM_ANGLE, N_DIMS };

struct unit {
  double factor; /* value in this unit times factor = value in SI */
  int dim[N_DIMS];
};

/* Parenthesised groups nest at most this deep: units are short, and a bound
 * keeps hostile scene text from recursing far. */
#define UNIT_MAX_PARENS 4
/* Largest |n| in "^n": no physical unit needs more, and it keeps
 * pow(factor, n) finite. */
#define UNIT_MAX_POWER 12
/* Longest symbol ("min", "rad", "deg" are 3 bytes; a prefix and "µ" add 3). */
#define UNIT_MAX_SYMBOL 8

struct symbol {
  const char *name;
  double factor;
  int dim[N_DIMS];
  bool prefixable;
};

static const struct symbol symbols[] = {
  {"m", 1.0, {0, 1, 0, 0}, true},
  {"g", 1e-3, {1, 0, 0, 0}, true},
  {"s", 1.0, {0, 0, 1, 0}, true},
  {"min", 60.0, {0, 0, 1, 0}, false},
  {"h", 3600.0, {0, 0, 1, 0}, false},
  {"Hz", 1.0, {0, 0, -1, 0}, true},
  {"N", 1.0, {1, 1, -2, 0}, true},
  {"Pa", 1.0, {1, -1, -2, 0}, true},
  {"J", 1.0, {1, 2, -2, 0}, true},
  {"W", 1.0, {1, 2, -3, 0}, true},
  {"l", 1e-3, {0, 3, 0, 0}, true},
  {"L", 1e-3, {0, 3, 0, 0}, true},
  {"rad", 1.0, {0, 0, 0, 1}, true},
  {"deg", M_PI / 180.0, {0, 0, 0, 1}, false},
  {"\xc2\xb0", M_PI / 180.0, {0, 0, 0, 1}, false}, /* the degree sign */
  {"%", 1e-2, {0, 0, 0, 0}, false},
  {"1", 1.0, {0, 0, 0, 0}, false},
};

struct prefix {
  const char *name;
  double factor;
};

static const struct prefix prefixes[] = {
  {"n", 1e-9}, {"u", 1e-6}, {"\xc2\xb5", 1e-6}, {"m", 1e-3}, {"c", 1e-2},
  {"d", 1e-1}, {"k", 1e3},  {"M", 1e6},         {"G", 1e9},
};

/* Names of common dimensions, for messages that say what was expected. */
struct dim_name {
  int dim[N_DIMS];
  const char *name; /* with its article */
};

static const struct dim_name dim_names[] = {
  {{0, 0, 0, 0}, "dimensionless"},
  {{0, 1, 0, 0}, "a length"},
  {{1, 0, 0, 0}, "a mass"},
  {{0, 0, 1, 0}, "a time"},
  {{0, 0, 0, 1}, "an angle"},
  {{0, 2, 0, 0}, "an area"},
  {{0, 3, 0, 0}, "a volume"},
  {{0, 1, -1, 0}, "a velocity"},
  {{0, 1, -2, 0}, "an acceleration"},
  {{0, 3, -1, 0}, "a discharge"},
  {{0, 2, -1, 0}, "an area per time"},
  {{0, 0, -1, 0}, "a rate"},
  {{1, 1, -2, 0}, "a force"},
  {{1, -1, -2, 0}, "a pressure"},
  {{1, 2, -2, 0}, "an energy"},
  {{1, 2, -3, 0}, "a power"},
  {{1, -3, 0, 0}, "a density"},
  {{1, -1, -1, 0}, "a dynamic viscosity"},
  {{1, -2, -1, 0}, "a linear resistance coefficient"},
  {{1, -4, 0, 0}, "a quadratic resistance coefficient"},
  {{1, -2, -2, 0}, "a pressure gradient"},
  {{0, 0, -1, 1}, "an angular velocity"},
};

static const char *dimension_name(const int *dim)
{
  for (size_t i = 0; i < sizeof dim_names / sizeof dim_names[0]; i++)
    if (memcmp(dim_names[i].dim, dim, sizeof dim_names[i].dim) == 0)
      return dim_names[i].name;
  return NULL;
}

static const struct symbol *find_symbol(const char *s, size_t len)
{
  for (size_t i = 0; i < sizeof symbols / sizeof symbols[0]; i++)
    if (strlen(symbols[i].name) == len && memcmp(symbols[i].name, s, len) == 0)
      return &symbols[i];
  return NULL;
}

/* A symbol with an optional SI prefix.  The whole text is tried first, so
 * that "m" is the metre, "min" the minute and "mm" the millimetre. */
static bool resolve_symbol(const char *s, size_t len, struct unit *u)
{
  const struct symbol *sym = find_symbol(s, len);
  double factor = 1.0;
  if (!sym) {
    for (size_t i = 0; i < sizeof prefixes / sizeof prefixes[0] && !sym; i++) {
      size_t plen = strlen(prefixes[i].name);
      if (len <= plen || memcmp(s, prefixes[i].name, plen) != 0) continue;
      const struct symbol *base = find_symbol(s + plen, len - plen);
      if (base && base->prefixable) {
        sym = base;
        factor = prefixes[i].factor;
      }
    }
  }
  if (!sym) return false;
  u->factor = factor * sym->factor;
  memcpy(u->dim, sym->dim, sizeof u->dim);
  return true;
}

static bool symbol_byte(char c)
{
  unsigned char b = (unsigned char)c;
  return (b >= 'a' && b <= 'z') || (b >= 'A' && b <= 'Z') || b == '%' ||
         b == '1' || b >= 0x80;
}

struct unit_parser {
  breach_ctx *ctx;
  const char *text; /* the whole expression, for messages */
  const char *p;
};

static void unit_mul(struct unit *acc, const struct unit *f, int power)
{
  acc->factor *= pow(f->factor, power);
  for (int d = 0; d < N_DIMS; d++) acc->dim[d] += power * f->dim[d];
}

static void skip_separators(struct unit_parser *up)
{
  while (*up->p == ' ' || *up->p == '\t' || *up->p == '*') up->p++;
}

/* "^n" after a factor, n an integer, possibly negative; 1 when absent. */
static int parse_power(struct unit_parser *up, int *power)
{
  *power = 1;
  if (*up->p != '^') return BREACH_OK;
  up->p++;
  char *end;
  long n = strtol(up->p, &end, 10);
  BREACH_CHECK(end != up->p && labs(n) <= UNIT_MAX_POWER, up->ctx,
               BREACH_ERR_INPUT, "unit '%s': expected an integer power "
               "between -%d and %d after '^'", up->text, UNIT_MAX_POWER,
               UNIT_MAX_POWER);
  up->p = end;
  *power = (int)n;
  return BREACH_OK;
}

static int parse_product(struct unit_parser *up, struct unit *out, int depth);

/* One factor: a symbol or a parenthesised product, with its power. */
static int parse_factor(struct unit_parser *up, struct unit *f, int depth)
{
  if (*up->p == '(') {
    BREACH_CHECK(depth < UNIT_MAX_PARENS, up->ctx, BREACH_ERR_INPUT,
                 "unit '%s': parentheses nested deeper than %d", up->text,
                 UNIT_MAX_PARENS);
    up->p++;
    BREACH_CALL(parse_product(up, f, depth + 1));
    BREACH_CHECK(*up->p == ')', up->ctx, BREACH_ERR_INPUT,
                 "unit '%s': missing ')'", up->text);
    up->p++;
  } else {
    const char *start = up->p;
    while (symbol_byte(*up->p)) up->p++;
    size_t len = (size_t)(up->p - start);
    BREACH_CHECK(len > 0, up->ctx, BREACH_ERR_INPUT,
                 "unit '%s': unexpected '%c'", up->text, *up->p);
    BREACH_CHECK(len <= UNIT_MAX_SYMBOL && resolve_symbol(start, len, f),
                 up->ctx, BREACH_ERR_INPUT, "unknown unit '%.*s' in '%s'",
                 (int)len, start, up->text);
  }
  int power;
  BREACH_CALL(parse_power(up, &power));
  struct unit g = {1.0, {0}};
  unit_mul(&g, f, power);
  *f = g;
  return BREACH_OK;
}

/* Factors separated by spaces or '*'; '/' divides by the factor after it. */
static int parse_product(struct unit_parser *up, struct unit *out, int depth)
{
  *out = (struct unit){1.0, {0}};
  for (;;) {
    skip_separators(up);
    if (*up->p == '\0' || *up->p == ')') return BREACH_OK;
    int sign = 1;
    if (*up->p == '/') {
      sign = -1;
      up->p++;
      skip_separators(up);
    }
    struct unit f;
    BREACH_CALL(parse_factor(up, &f, depth));
    unit_mul(out, &f, sign);
  }
}

static int unit_parse(breach_ctx *ctx, const char *text, struct unit *u)
{
  struct unit_parser up = {ctx, text ? text : "", text ? text : ""};
  BREACH_CALL(parse_product(&up, u, 0));
  BREACH_CHECK(*up.p == '\0', ctx, BREACH_ERR_INPUT,
               "unit '%s': unmatched ')'", up.text);
  return BREACH_OK;
}

int breach_unit_factor(breach_ctx *ctx, const char *from, const char *to,
                       double *factor)
{
  struct unit a, b;
  BREACH_CALL(unit_parse(ctx, from, &a));
  BREACH_CALL(unit_parse(ctx, to, &b));
  if (memcmp(a.dim, b.dim, sizeof a.dim) != 0) {
    const char *want = dimension_name(b.dim);
    if (!want)
      return BREACH_ERROR(ctx, BREACH_ERR_INPUT,
                          "unit '%s' cannot be converted to '%s'", from, to);
    if (strcmp(want, "dimensionless") == 0)
      return BREACH_ERROR(ctx, BREACH_ERR_INPUT,
                          "unit '%s' is not dimensionless (expected a plain "
                          "number)", from);
    return BREACH_ERROR(ctx, BREACH_ERR_INPUT,
                        "unit '%s' is not %s (expected %s)", from, want, to);
  }
  *factor = a.factor / b.factor;
  return BREACH_OK;
}
