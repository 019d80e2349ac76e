/* Message helpers: breach_suggest finds a plausible typo's intended name
 * (substitution, insertion, deletion, swap, case) and nothing for a
 * different word; breach_format_point writes 2D and 3D points and
 * truncates safely. */
#include "test.h"

#include <string.h>

static void test_suggest(void)
{
  static const char *const names[] = {"walls", "inlet", NULL, "outlet", "dt_max"};
  const size_t n = sizeof names / sizeof names[0];
  T_CHECK(breach_suggest("wals", names, n) == names[0]);     /* deletion */
  T_CHECK(breach_suggest("inlte", names, n) == names[1]);    /* swap */
  T_CHECK(breach_suggest("Outlet", names, n) == names[3]);   /* case */
  T_CHECK(breach_suggest("dt_mx", names, n) == names[4]);
  T_CHECK(breach_suggest("wallss", names, n) == names[0]);   /* insertion */
  T_CHECK(breach_suggest("porosity", names, n) == NULL);     /* no typo */
  T_CHECK(breach_suggest("ab", names, n) == NULL);           /* whole word */
  T_CHECK(breach_suggest("", names, n) == NULL);
  T_CHECK(breach_suggest(NULL, names, n) == NULL);
  T_CHECK(breach_suggest("walls", names, 0) == NULL);
  /* ties: the earlier candidate */
  static const char *const tie[] = {"cat", "car"};
  T_CHECK(breach_suggest("caX", tie, 2) == tie[0]);
  /* words longer than 64 bytes are never compared */
  char longw[80];
  memset(longw, 'a', sizeof longw - 1);
  longw[sizeof longw - 1] = '\0';
  const char *const longs[] = {longw};
  T_CHECK(breach_suggest(longw, longs, 1) == NULL);
}

static void test_format_point(void)
{
  char buf[BREACH_POINT_TEXT_BYTES];
  const double x[3] = {0.25, 1.5, 2};
  T_CHECK(strcmp(breach_format_point(buf, sizeof buf, x, 2), "(0.25, 1.5)") == 0);
  T_CHECK(strcmp(breach_format_point(buf, sizeof buf, x, 3), "(0.25, 1.5, 2)") == 0);
  T_CHECK(strcmp(breach_format_point(buf, sizeof buf, x, 1), "(0.25)") == 0);
  T_CHECK(strcmp(breach_format_point(buf, sizeof buf, x, 0), "()") == 0);
  const double big[3] = {-1.23456789e-300, -9.87654321e+300, -1.5e-7};
  breach_format_point(buf, sizeof buf, big, 3);
  T_CHECK(strcmp(buf, "(-1.23457e-300, -9.87654e+300, -1.5e-07)") == 0);
  /* truncation keeps the buffer terminated */
  char small[8];
  memset(small, 'x', sizeof small);
  T_CHECK(breach_format_point(small, sizeof small, x, 3) == small);
  T_CHECK(strlen(small) == sizeof small - 1);
  T_CHECK(strncmp(small, "(0.25, ", 7) == 0);
  for (size_t size = 1; size < 16; size++) {
    char b[16];
    memset(b, 'x', sizeof b);
    breach_format_point(b, size, x, 3);
    T_CHECK(strlen(b) == (size - 1 < 14 ? size - 1 : 14));
  }
}

int main(void)
{
  test_suggest();
  test_format_point();
  return t_done("message");
}
