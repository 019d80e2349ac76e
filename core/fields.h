/* Field registry.  Private to the kernel. */
#ifndef BREACH_CORE_FIELDS_H
#define BREACH_CORE_FIELDS_H

#include <breach/plugin.h>

int breach_fields_create(breach_ctx *ctx, breach_fields **fields);
void breach_fields_destroy(breach_fields **fields);
/* Allocate every declared field (ncomp -1 becomes dim), zero-filled. */
int breach_fields_allocate(breach_fields *fields, breach_idx n_nodes,
                           breach_idx n_elems, int dim);
size_t breach_fields_count(const breach_fields *fields);
breach_field *breach_fields_at(breach_fields *fields, size_t i);
int breach_field_history(const breach_field *field);
unsigned breach_field_access(const breach_field *field);
const char *breach_field_unit(const breach_field *field);
const char *breach_field_doc(const breach_field *field);

/* Start of a step: shift every history (slot k <- k-1, slot 0 keeps its
 * value) and keep what rollback needs to undo it (no allocation). */
int breach_fields_begin_step(breach_fields *fields);
/* Undo the last begin_step for all fields: every slot as it was. */
int breach_fields_rollback(breach_fields *fields);
/* Bytes held by field data. */
size_t breach_fields_bytes(const breach_fields *fields);

#endif
