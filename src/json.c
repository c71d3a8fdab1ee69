/* json.c: the JSON writer of json.h. */
#include "json.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "dr_assert.h"

const char *dr_fmt_double(char *buf, size_t len, double v) {
  if (isnan(v)) snprintf(buf, len, "nan");
  else if (isinf(v)) snprintf(buf, len, v > 0 ? "inf" : "-inf");
  else {
    char e[48];
    int p = 1;
    for (; p < 17; p++) { /* %.16e (17 digits) always reads back */
      snprintf(e, sizeof e, "%.*e", p - 1, v);
      if (strtod(e, NULL) == v) break;
    }
    snprintf(e, sizeof e, "%.*e", p - 1, v);
    int x = atoi(strchr(e, 'e') + 1);
    if (x >= -4 && x < 16) snprintf(buf, len, "%.*f", p - 1 - x > 0 ? p - 1 - x : 0, v);
    else snprintf(buf, len, "%s", e);
  }
  return buf;
}

void dr_json_put_number(FILE *f, double v) {
  char b[48];
  fputs(isfinite(v) ? dr_fmt_double(b, sizeof b, v) : "null", f);
}

/* length of the well-formed UTF-8 sequence at s (RFC 3629: no overlongs, no surrogates, at
 * most U+10FFFF), or 0 */
static int utf8_len(const unsigned char *s) {
  unsigned c = s[0];
  int n = c >= 0xF0 ? 4 : c >= 0xE0 ? 3 : c >= 0xC2 ? 2 : 0;
  if (n == 0 || c > 0xF4) return 0;
  for (int i = 1; i < n; i++)
    if ((s[i] & 0xC0) != 0x80) return 0;
  if (c == 0xE0 && s[1] < 0xA0) return 0; /* overlong */
  if (c == 0xED && s[1] >= 0xA0) return 0; /* surrogate */
  if (c == 0xF0 && s[1] < 0x90) return 0;  /* overlong */
  if (c == 0xF4 && s[1] >= 0x90) return 0; /* above U+10FFFF */
  return n;
}

void dr_json_put_string(FILE *f, const char *str) {
  const unsigned char *s = (const unsigned char *)(str ? str : "");
  fputc('"', f);
  while (*s) {
    unsigned c = *s;
    if (c == '"' || c == '\\') fprintf(f, "\\%c", c);
    else if (c == '\n') fputs("\\n", f);
    else if (c == '\r') fputs("\\r", f);
    else if (c == '\t') fputs("\\t", f);
    else if (c == '\b') fputs("\\b", f);
    else if (c == '\f') fputs("\\f", f);
    else if (c < 0x20 || c == 0x7F) fprintf(f, "\\u%04x", c);
    else if (c < 0x80) fputc((int)c, f);
    else {
      int n = utf8_len(s);
      if (n) {
        fwrite(s, 1, (size_t)n, f);
        s += n;
        continue;
      }
      fputs("\\ufffd", f);
    }
    s++;
  }
  fputc('"', f);
}

void dr_json_init(dr_json *j, FILE *f) {
  memset(j, 0, sizeof *j);
  j->f = f;
  j->colon = ":";
  j->comma = ",";
}

void dr_json_spaced(dr_json *j) {
  j->colon = ": ";
  j->comma = ", ";
}

void dr_json_init_members(dr_json *j, FILE *f) {
  dr_json_init(j, f);
  j->depth = 1;
}

/* before a value: the comma after an earlier one of the same container */
static void sep(dr_json *j) {
  if (j->after_key) {
    j->after_key = 0;
    return;
  }
  if (j->depth > 0 && j->n[j->depth - 1]++) fputs(j->comma, j->f);
}

static void open_(dr_json *j, char c) {
  sep(j);
  DR_ASSERT(j->depth < DR_JSON_MAX_DEPTH);
  fputc(c, j->f);
  j->n[j->depth++] = 0;
}

static void close_(dr_json *j, char c) {
  DR_ASSERT(j->depth > 0 && !j->after_key);
  j->depth--;
  fputc(c, j->f);
}

void dr_json_object(dr_json *j) { open_(j, '{'); }
void dr_json_end_object(dr_json *j) { close_(j, '}'); }
void dr_json_array(dr_json *j) { open_(j, '['); }
void dr_json_end_array(dr_json *j) { close_(j, ']'); }

void dr_json_key_n(dr_json *j, const char *key, size_t n) {
  char buf[256];
  if (n >= sizeof buf) n = sizeof buf - 1;
  memcpy(buf, key, n);
  buf[n] = '\0';
  sep(j);
  dr_json_put_string(j->f, buf);
  fputs(j->colon, j->f);
  j->after_key = 1;
}

void dr_json_key(dr_json *j, const char *key) { dr_json_key_n(j, key, strlen(key)); }

void dr_json_string(dr_json *j, const char *s) {
  sep(j);
  dr_json_put_string(j->f, s);
}

void dr_json_number(dr_json *j, double v) {
  sep(j);
  dr_json_put_number(j->f, v);
}

void dr_json_int(dr_json *j, long long v) {
  sep(j);
  fprintf(j->f, "%lld", v);
}

void dr_json_uint(dr_json *j, unsigned long long v) {
  sep(j);
  fprintf(j->f, "%llu", v);
}

void dr_json_bool(dr_json *j, int v) {
  sep(j);
  fputs(v ? "true" : "false", j->f);
}

void dr_json_null(dr_json *j) {
  sep(j);
  fputs("null", j->f);
}

void dr_json_members(dr_json *j, const char *text) {
  if (!text || !text[0]) return;
  DR_ASSERT(j->depth > 0 && !j->after_key);
  if (j->n[j->depth - 1]++) fputs(j->comma, j->f);
  fputs(text, j->f);
}
