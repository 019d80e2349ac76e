#include "ctx.h"
#include <stdio.h>
int main(int argc, char **argv) { (void)argc; (void)argv; printf("breach %s\n", breach_version()); return 0; }
