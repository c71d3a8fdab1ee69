/* config.h: YAML scenario files -> dr_spec.
 *
 * A file is a YAML mapping; nested mappings flatten to dotted keys, so `release: {height: 15}`
 * and `release.height: 15` are the same key. A top-level `include:` (a path or a list of
 * paths, relative to the including file) is read first, then the file's own keys override.
 * Sequences of scalars become "[a, b, c]" (3-vectors, choice lists). Unknown keys are errors
 * naming file, line, key and value. Sections listed as `extra` (e.g. "dispersions",
 * "campaign") are kept for the caller instead of being applied to the spec.
 *
 * Refused, each naming file:line and the key: a path that is not a regular file
 * (directory, /dev/zero, FIFO), a file over 1 MiB or holding a NUL byte, YAML aliases
 * (*name: a recursive alias or an alias bomb), nesting deeper than 16 levels, a second
 * YAML document, a key given twice in one file (a key from an include may be overridden),
 * mappings or lists as keys, more than 20000 keys.
 *
 * The functions below return a dr_rc (dr_rc.h): DR_BAD_INPUT with the message in err, or
 * DR_FAIL when out of memory. */
#ifndef DR_CONFIG_H
#define DR_CONFIG_H
#include <stddef.h>

#include <droprig/model.h>

#include "dr_rc.h"
#include "spec.h"

typedef struct dr_config_entry {
  char key[128];   /* dotted key */
  char value[512]; /* scalar text or "[a, b, c]" */
  char file[256];  /* file the entry came from */
  int line;        /* 1-based line in that file */
  int load;        /* which file load it came from (1 = the top file); a key may appear
                    * once per load, later loads (the including file) override */
} dr_config_entry;

typedef struct dr_config_doc {
  int n, cap;
  int nloads;      /* files read (the top file and its includes) */
  dr_config_entry *e;
  char *text;      /* the top file's text, verbatim */
} dr_config_doc;

/* the text of a regular file of at most 1 MiB without NUL bytes, NUL-terminated, into *out (malloc;
 * the caller frees) and its length *len; messages name the file and call it what ("config file") */
dr_rc dr_read_text_file(const char *path, const char *what, char **out, size_t *len, char *err, size_t errlen);
dr_rc dr_config_read(const char *path, dr_config_doc *doc, char *err, size_t errlen);
/* the same reader over a text held in memory (a stored attribute): name stands for the
 * file in entries and messages ("NAME:LINE"); `include:` is refused */
dr_rc dr_config_read_text(const char *name, const char *text, dr_config_doc *doc, char *err, size_t errlen);
void dr_config_free(dr_config_doc *doc);
/* apply entries whose first key component is not in extra (NULL-terminated list) */
dr_rc dr_config_apply(const dr_config_doc *doc, dr_spec *spec, const char *const *extra, char *err,
                      size_t errlen);
/* `key=value` from the command line */
dr_rc dr_config_apply_set(dr_spec *spec, const char *assignment, char *err, size_t errlen);
/* err of a failed dr_spec_validate(spec, path, ...) ("PATH: key 'K': ...") rewritten to
 * name the file:line that set K (or the first dotted key in the message that doc sets) */
void dr_config_locate_error(const dr_config_doc *doc, const char *path, char *err, size_t errlen);
/* dr_config_load_spec and dr_config_load_trial_spec (a file to a validated spec): the public
 * droprig/model.h */

#endif
