/* Output: HDF5 + XDMF, probes, series (being written). */
#include "test.h"

int main(void) { return t_done("output"); }
