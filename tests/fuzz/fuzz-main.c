/* Replays fuzz inputs without libFuzzer: calls LLVMFuzzerTestOneInput on
 * every file named on the command line and on every regular file in the
 * directories named there (one level), so that a corpus runs as an
 * ordinary test with any compiler. */
#include <dirent.h>
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static int run_file(const char *path)
{
  FILE *f = fopen(path, "rb");
  if (!f) {
    fprintf(stderr, "fuzz-main: cannot open '%s': %s\n", path, strerror(errno));
    return 1;
  }
  size_t cap = 4096, n = 0;
  uint8_t *buf = malloc(cap);
  while (buf) {
    n += fread(buf + n, 1, cap - n, f);
    if (n < cap) break;
    uint8_t *bigger = realloc(buf, cap * 2);
    if (!bigger) {
      free(buf);
      buf = NULL;
      break;
    }
    buf = bigger;
    cap *= 2;
  }
  int failed = ferror(f) || !buf;
  fclose(f);
  if (failed) {
    fprintf(stderr, "fuzz-main: cannot read '%s'\n", path);
    free(buf);
    return 1;
  }
  LLVMFuzzerTestOneInput(buf, n);
  free(buf);
  return 0;
}

static int run_dir(const char *dir, int *count)
{
  DIR *d = opendir(dir);
  if (!d) {
    fprintf(stderr, "fuzz-main: cannot open '%s': %s\n", dir, strerror(errno));
    return 1;
  }
  int failures = 0;
  for (struct dirent *e; (e = readdir(d));) {
    if (e->d_name[0] == '.') continue;
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
    struct stat st;
    if (stat(path, &st) != 0 || !S_ISREG(st.st_mode)) continue;
    failures += run_file(path);
    ++*count;
  }
  closedir(d);
  return failures;
}

int main(int argc, char **argv)
{
  int failures = 0, count = 0;
  for (int i = 1; i < argc; i++) {
    struct stat st;
    if (stat(argv[i], &st) == 0 && S_ISDIR(st.st_mode)) {
      failures += run_dir(argv[i], &count);
    } else {
      failures += run_file(argv[i]);
      count++;
    }
  }
  printf("fuzz-main: %d inputs replayed, %d unreadable\n", count, failures);
  return failures || count == 0 ? 1 : 0;
}
