/* Field registry.  Private to the kernel.
 *
 * Life cycle: create; every module declares the fields it reads and writes
 * (breach_fields_declare, merging declarations by name); allocate once the
 * mesh is known; then per time step begin_step, and on rejection rollback.
 *
 * Storage: one contiguous block per field holding history + 1 slots, slot k
 * at data + k * stride with stride = capacity * ncomp (capacity is the entity
 * count for node and element fields, and at least the particle count for
 * particle fields).  Data are zero-filled at allocation.
 *
 * History and rollback, exactly:
 * - begin_step, for every field with history h >= 1: saves slot h into a
 *   backup buffer, then shifts slot k <- slot k-1 for k = h..1; slot 0 keeps
 *   its value (the module overwrites it during the step).  For restored
 *   fields with history 0 it saves a copy of slot 0.  A field is restored
 *   when it is STATE, or some plugin writes it, unless its writer declares
 *   it RECOMPUTED and no other plugin reads it.  Particle fields with STATE or
 *   history save the particle count and every slot, packed.
 * - rollback undoes the last begin_step: for fields with history >= 1 every
 *   slot is shifted back (slot k-1 <- slot k) and slot h restored from the
 *   backup, so slot 0 gets the value it had at begin_step whether or not the
 *   field is restored; restored fields with history 0 get slot 0 back from
 *   the copy; particle fields get the count and every slot back.  Other
 *   fields without history are left as they are (pure outputs, recomputed
 *   at the writer's next advance).  A second rollback without a begin_step in between is an
 *   error.
 * - During a step a module writes slot 0 only; slots >= 1 are the previous
 *   steps and read-only (rollback rebuilds slot k-1 from slot k).
 * - The backup buffers are allocated at allocate time (particle backups are
 *   grown only when the particle capacity grows): no allocation in the time
 *   loop. */
#ifndef BREACH_CORE_FIELDS_H
#define BREACH_CORE_FIELDS_H

#include <breach/plugin.h>

/* Deepest history a field may ask for: a multistep scheme of order 5 needs
 * 4 previous steps; anything beyond this is a declaration error. */
#define BREACH_FIELD_MAX_HISTORY 8

/* Particle field data move when breach_fields_resize_particles grows the
 * capacity: fetch pointers (and N_Vector views, whose length is the count
 * at creation) again after a resize. */

int breach_fields_create(breach_ctx *ctx, breach_fields **fields);
void breach_fields_destroy(breach_fields **fields);
/* Allocate every declared field (ncomp -1 becomes dim), zero-filled.
 * Particle fields start with 0 particles.  Once only; declaring afterwards
 * is an error.  BREACH_ERR_PLUGIN when a field declared with ncomp -1 by one
 * module and a fixed count by another disagree once dim is known. */
int breach_fields_allocate(breach_fields *fields, breach_idx n_nodes,
                           breach_idx n_elems, int dim);
/* Whether breach_fields_allocate ran. */
bool breach_fields_allocated(const breach_fields *fields);
/* Mesh dimension given to allocate (0 before). */
int breach_fields_dim(const breach_fields *fields);
size_t breach_fields_count(const breach_fields *fields);
breach_field *breach_fields_at(breach_fields *fields, size_t i);
int breach_field_history(const breach_field *field);
unsigned breach_field_access(const breach_field *field);
const char *breach_field_unit(const breach_field *field);
const char *breach_field_doc(const breach_field *field);
/* Whether the field was declared with ncomp -1 (a vector of the mesh
 * dimension): output pads such 2D vectors to 3 components. */
bool breach_field_is_vector(const breach_field *field);
/* Names of the modules that declared the field, ", " separated. */
const char *breach_field_declarers(const breach_field *field);

/* A view of the registry for one plugin instance `who`, declared from the
 * scene entry at `where`: the names the plugin declares and finds pass
 * through `bindings` (a map plugin name -> scene name, may be NULL), and
 * its declarations are recorded as the instance's.  Owned by the
 * registry. */
int breach_fields_view_create(breach_fields *fields, const char *who,
                              const char *where, const breach_snode *bindings,
                              breach_fields **view);
/* After every plugin's init: a binding of a name its plugin never
 * declared, and a required read that no plugin writes, are errors naming
 * the plugins, the field and the scene locations.  (Two writers, and
 * writer and reader disagreeing on location or components, are refused
 * when declared.) */
int breach_fields_check_contract(breach_fields *fields);
/* Whether some plugin writes the field, and which (NULL: none). */
const char *breach_field_writer(const breach_field *field);
/* Whether rollback restores it (valid after allocation). */
bool breach_field_restored(const breach_field *field);
/* Declaration i of the field: the declarer and its access bits. */
size_t breach_field_declaration_count(const breach_field *field);
void breach_field_declaration(const breach_field *field, size_t i,
                              const char **who, unsigned *access);

/* Start of a step: shift every history and keep what rollback needs (see
 * above).  No allocation. */
int breach_fields_begin_step(breach_fields *fields);
/* Undo the last begin_step (see above).  BREACH_ERR_INTERNAL when there is
 * no begin_step to undo. */
int breach_fields_rollback(breach_fields *fields);
/* Bytes held by field data and rollback backups. */
size_t breach_fields_bytes(const breach_fields *fields);

#endif
