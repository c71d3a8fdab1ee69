/* json.h: the one JSON writer (RFC 8259) of droprig: `trial --json`, `replay --json`,
 * `sensitivity --json` and the campaign's JSON fragments all write through it.
 *
 * Strings are escaped as RFC 8259 section 7 requires: '"' and '\\' with a backslash, the
 * control characters U+0000..U+001F as \b \f \n \r \t or \u00XX, and bytes that are not
 * well-formed UTF-8 as \ufffd (the replacement character), so any file name gives a valid
 * document. Numbers are the shortest decimal that reads back to the same double
 * (dr_fmt_double); NaN and infinities, which JSON cannot hold, are written as null. */
#ifndef DR_JSON_H
#define DR_JSON_H
#include <stddef.h>
#include <stdio.h>

#define DR_JSON_MAX_DEPTH 32

/* a writer of one document onto f: it places the commas and colons */
typedef struct dr_json {
  FILE *f;
  int depth;                          /* open objects and arrays */
  unsigned char n[DR_JSON_MAX_DEPTH]; /* values written so far at each depth (0, or 1 = more) */
  int after_key;                      /* a key was written: its value follows without a comma */
  const char *colon, *comma;          /* separators: ":" and "," (dr_json_init), or ": " and ", " */
} dr_json;

void dr_json_init(dr_json *j, FILE *f);
/* separators with a space after them (": ", ", "), for a document people read */
void dr_json_spaced(dr_json *j);
/* a writer of members only, as if inside an object whose braces someone else writes (the
 * extra_json of dr_result_write_json) */
void dr_json_init_members(dr_json *j, FILE *f);
void dr_json_object(dr_json *j); /* { */
void dr_json_end_object(dr_json *j);
void dr_json_array(dr_json *j);  /* [ */
void dr_json_end_array(dr_json *j);
/* a member's name inside an object (n bytes of key; dr_json_key: the whole string) */
void dr_json_key(dr_json *j, const char *key);
void dr_json_key_n(dr_json *j, const char *key, size_t n);
void dr_json_string(dr_json *j, const char *s);
void dr_json_number(dr_json *j, double v);
void dr_json_int(dr_json *j, long long v);
void dr_json_uint(dr_json *j, unsigned long long v);
void dr_json_bool(dr_json *j, int v);
void dr_json_null(dr_json *j);
/* members already written as JSON text ("\"a\":1,\"b\":2") added to the open object */
void dr_json_members(dr_json *j, const char *text);

/* the pieces on their own: s as a quoted JSON string, v as a JSON number or null */
void dr_json_put_string(FILE *f, const char *s);
void dr_json_put_number(FILE *f, double v);
/* the shortest decimal that reads back (strtod) to v, as Python's repr writes it: fixed
 * notation for exponents -4 .. 15 ("30", "0.6", "0.0001"), else d.ddde+XX ("1e-05", "1e+16");
 * "nan", "inf", "-inf" for those. Returns buf (at least 32 bytes). */
const char *dr_fmt_double(char *buf, size_t len, double v);

#endif
