/* report_doc.c: growable strings, the report's number formats, and a small document
 * model (headings, paragraphs, tables, images, code) rendered to Markdown and HTML, so
 * that both formats carry the same text and the same numbers. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "report_impl.h"

/* ------------------------------------------------------------ strings */

static int sb_reserve(dr_sbuf *b, size_t extra) {
  if (b->oom) return -1;
  if (b->n + extra + 1 <= b->cap) return 0;
  size_t cap = b->cap ? b->cap : 256;
  while (cap < b->n + extra + 1) cap *= 2;
  char *s = realloc(b->s, cap);
  if (!s) {
    b->oom = 1;
    return -1;
  }
  b->s = s;
  b->cap = cap;
  return 0;
}

void dr_sb_put(dr_sbuf *b, const char *s, size_t n) {
  if (sb_reserve(b, n) < 0) return;
  memcpy(b->s + b->n, s, n);
  b->n += n;
  b->s[b->n] = '\0';
}

void dr_sb_puts(dr_sbuf *b, const char *s) { dr_sb_put(b, s, strlen(s)); }

void dr_sb_vprintf(dr_sbuf *b, const char *fmt, va_list ap) {
  va_list ap2;
  va_copy(ap2, ap);
  int k = vsnprintf(NULL, 0, fmt, ap2);
  va_end(ap2);
  if (k < 0 || sb_reserve(b, (size_t)k) < 0) return;
  vsnprintf(b->s + b->n, (size_t)k + 1, fmt, ap);
  b->n += (size_t)k;
}

void dr_sb_printf(dr_sbuf *b, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  dr_sb_vprintf(b, fmt, ap);
  va_end(ap);
}

const char *dr_sb_str(const dr_sbuf *b) { return b->s ? b->s : ""; }

void dr_sb_free(dr_sbuf *b) {
  free(b->s);
  memset(b, 0, sizeof *b);
}

char *dr_strdup(const char *s) {
  size_t n = strlen(s) + 1;
  char *p = malloc(n);
  if (p) memcpy(p, s, n);
  return p;
}

/* ------------------------------------------------------------ numbers */

const char *dr_fmt_g(char *buf, size_t len, double v) {
  if (!isfinite(v)) snprintf(buf, len, "n/a");
  else snprintf(buf, len, "%.4g", v == 0.0 ? 0.0 : v); /* no "-0" */
  return buf;
}

const char *dr_fmt_pct(char *buf, size_t len, double fraction) {
  if (!isfinite(fraction)) snprintf(buf, len, "n/a");
  else snprintf(buf, len, "%.2f %%", 100.0 * fraction + 0.0);
  return buf;
}

const char *dr_fmt_fixed(char *buf, size_t len, double v, int decimals) {
  if (!isfinite(v)) snprintf(buf, len, "n/a");
  else {
    snprintf(buf, len, "%.*f", decimals, v);
    /* "-0.00" -> "0.00" */
    if (buf[0] == '-' && strspn(buf + 1, "0.") == strlen(buf + 1)) memmove(buf, buf + 1, strlen(buf));
  }
  return buf;
}

/* ------------------------------------------------------------ document */

static dr_doc_block *doc_add(dr_doc *d, int kind) {
  if (d->oom) return NULL;
  if (d->n == d->cap) {
    size_t cap = d->cap ? 2 * d->cap : 64;
    dr_doc_block *b = realloc(d->b, cap * sizeof *b);
    if (!b) {
      d->oom = 1;
      return NULL;
    }
    d->b = b;
    d->cap = cap;
  }
  dr_doc_block *b = &d->b[d->n++];
  memset(b, 0, sizeof *b);
  b->kind = kind;
  return b;
}

static char *doc_dup(dr_doc *d, const char *s) {
  if (!s) return NULL;
  char *p = dr_strdup(s);
  if (!p) d->oom = 1;
  return p;
}

void dr_doc_heading(dr_doc *d, int level, const char *text) {
  dr_doc_block *b = doc_add(d, DR_DOC_HEADING);
  if (!b) return;
  b->level = level < 1 ? 1 : level > 3 ? 3 : level;
  b->text = doc_dup(d, text);
}

void dr_doc_para(dr_doc *d, const char *fmt, ...) {
  dr_sbuf s = {0};
  va_list ap;
  va_start(ap, fmt);
  dr_sb_vprintf(&s, fmt, ap);
  va_end(ap);
  if (s.oom) d->oom = 1;
  dr_doc_block *b = doc_add(d, DR_DOC_PARA);
  if (b) b->text = doc_dup(d, dr_sb_str(&s));
  dr_sb_free(&s);
}

void dr_doc_code(dr_doc *d, const char *title, const char *lang, const char *text) {
  dr_doc_block *b = doc_add(d, DR_DOC_CODE);
  if (!b) return;
  b->text = doc_dup(d, text ? text : "");
  b->aux = doc_dup(d, title ? title : "");
  b->lang = doc_dup(d, lang ? lang : "");
}

void dr_doc_image(dr_doc *d, const char *file, const char *caption) {
  dr_doc_block *b = doc_add(d, DR_DOC_IMAGE);
  if (!b) return;
  b->aux = doc_dup(d, file);
  b->text = doc_dup(d, caption ? caption : "");
}

void dr_doc_image_sized(dr_doc *d, const char *file, const char *caption, int width, int height) {
  dr_doc_image(d, file, caption);
  if (d->oom || !d->n || d->b[d->n - 1].kind != DR_DOC_IMAGE) return;
  d->b[d->n - 1].width = width;
  d->b[d->n - 1].height = height;
}

static void table_push(dr_doc *d, dr_doc_block *b, const char *text) {
  if (d->oom) return;
  if ((b->ncells & (b->ncells - 1)) == 0) { /* grow at powers of two */
    size_t cap = b->ncells ? 2 * b->ncells : 16;
    char **c = realloc(b->cells, cap * sizeof *c);
    if (!c) {
      d->oom = 1;
      return;
    }
    b->cells = c;
  }
  char *p = doc_dup(d, text);
  if (p) b->cells[b->ncells++] = p;
}

void dr_doc_table(dr_doc *d, int ncols, const char *const *header, const char *align) {
  dr_doc_block *b = doc_add(d, DR_DOC_TABLE);
  if (!b) return;
  b->ncols = ncols;
  b->align = calloc((size_t)ncols + 1, 1);
  if (!b->align) {
    d->oom = 1;
    return;
  }
  for (int i = 0; i < ncols; i++) b->align[i] = align && align[i] == 'r' ? 'r' : 'l';
  for (int i = 0; i < ncols; i++) table_push(d, b, header[i]);
}

void dr_doc_cell(dr_doc *d, const char *fmt, ...) {
  if (d->oom || d->n == 0 || d->b[d->n - 1].kind != DR_DOC_TABLE) return;
  dr_sbuf s = {0};
  va_list ap;
  va_start(ap, fmt);
  dr_sb_vprintf(&s, fmt, ap);
  va_end(ap);
  if (s.oom) d->oom = 1;
  table_push(d, &d->b[d->n - 1], dr_sb_str(&s));
  dr_sb_free(&s);
}

void dr_doc_free(dr_doc *d) {
  for (size_t i = 0; i < d->n; i++) {
    dr_doc_block *b = &d->b[i];
    free(b->text);
    free(b->aux);
    free(b->lang);
    for (size_t k = 0; k < b->ncells; k++) free(b->cells[k]);
    free(b->cells);
    free(b->align);
  }
  free(d->b);
  memset(d, 0, sizeof *d);
}

/* ------------------------------------------------------------ markdown */

/* text with `code` spans: Markdown keeps them; escape what would start emphasis or
 * break a table cell outside of them */
static void md_inline(dr_sbuf *o, const char *s, int in_table) {
  int code = 0;
  for (; *s; s++) {
    char ch = *s;
    if (ch == '`') {
      code = !code;
      dr_sb_put(o, s, 1);
      continue;
    }
    if (ch == '\n' && in_table) {
      dr_sb_puts(o, " ");
      continue;
    }
    if (ch == '|' && in_table) {
      dr_sb_puts(o, "\\|");
      continue;
    }
    if (!code && (ch == '*' || ch == '_' || ch == '<' || ch == '[' || ch == ']' || ch == '\\')) {
      /* an underscore inside a word never starts emphasis in CommonMark */
      if (ch == '_' && s[1] && s[1] != ' ') {
        dr_sb_put(o, s, 1);
        continue;
      }
      dr_sb_puts(o, "\\");
    }
    dr_sb_put(o, s, 1);
  }
}

static size_t longest_backtick_run(const char *s) {
  size_t best = 0, run = 0;
  for (; *s; s++) {
    run = *s == '`' ? run + 1 : 0;
    if (run > best) best = run;
  }
  return best;
}

void dr_doc_render_md(const dr_doc *d, dr_sbuf *o) {
  for (size_t i = 0; i < d->n; i++) {
    const dr_doc_block *b = &d->b[i];
    switch (b->kind) {
    case DR_DOC_HEADING:
      for (int k = 0; k < b->level; k++) dr_sb_puts(o, "#");
      dr_sb_puts(o, " ");
      md_inline(o, b->text, 0);
      dr_sb_puts(o, "\n\n");
      break;
    case DR_DOC_PARA:
      md_inline(o, b->text, 0);
      dr_sb_puts(o, "\n\n");
      break;
    case DR_DOC_IMAGE:
      dr_sb_puts(o, "![");
      md_inline(o, b->text, 1);
      dr_sb_printf(o, "](%s)\n\n", b->aux);
      if (b->text[0]) {
        dr_sb_puts(o, "*Figure: ");
        md_inline(o, b->text, 0);
        dr_sb_puts(o, "*\n\n");
      }
      break;
    case DR_DOC_CODE: {
      size_t fence = longest_backtick_run(b->text) + 1;
      if (fence < 3) fence = 3;
      if (b->aux[0]) {
        md_inline(o, b->aux, 0);
        dr_sb_puts(o, ":\n\n");
      }
      for (size_t k = 0; k < fence; k++) dr_sb_puts(o, "`");
      dr_sb_printf(o, "%s\n%s", b->lang, b->text);
      if (b->text[0] && b->text[strlen(b->text) - 1] != '\n') dr_sb_puts(o, "\n");
      for (size_t k = 0; k < fence; k++) dr_sb_puts(o, "`");
      dr_sb_puts(o, "\n\n");
      break;
    }
    case DR_DOC_TABLE: {
      size_t nc = (size_t)b->ncols;
      if (nc == 0) break;
      for (size_t k = 0; k < b->ncells; k++) {
        size_t col = k % nc;
        dr_sb_puts(o, col == 0 ? "| " : " | ");
        md_inline(o, b->cells[k], 1);
        if (col == nc - 1 || k + 1 == b->ncells) {
          dr_sb_puts(o, " |\n");
          if (k == nc - 1) { /* after the header */
            for (size_t c2 = 0; c2 < nc; c2++)
              dr_sb_puts(o, b->align[c2] == 'r' ? "| ---: " : "| --- ");
            dr_sb_puts(o, "|\n");
          }
        }
      }
      dr_sb_puts(o, "\n");
      break;
    }
    }
  }
}

/* ------------------------------------------------------------ html */

static void html_esc(dr_sbuf *o, const char *s, int inline_code) {
  int code = 0;
  for (; *s; s++) {
    switch (*s) {
    case '&': dr_sb_puts(o, "&amp;"); break;
    case '<': dr_sb_puts(o, "&lt;"); break;
    case '>': dr_sb_puts(o, "&gt;"); break;
    case '"': dr_sb_puts(o, "&quot;"); break;
    case '`':
      if (inline_code) {
        dr_sb_puts(o, code ? "</code>" : "<code>");
        code = !code;
      } else {
        dr_sb_puts(o, "`");
      }
      break;
    default: dr_sb_put(o, s, 1);
    }
  }
  if (code) dr_sb_puts(o, "</code>");
}

/* id for a heading: lowercase letters and digits, runs of others as one '-' */
static void html_id(dr_sbuf *o, const char *s) {
  int dash = 0;
  dr_sb_puts(o, "s-");
  for (; *s; s++) {
    char ch = *s;
    if ((ch >= 'a' && ch <= 'z') || (ch >= '0' && ch <= '9')) {
      dr_sb_put(o, &ch, 1);
      dash = 0;
    } else if (ch >= 'A' && ch <= 'Z') {
      ch = (char)(ch - 'A' + 'a');
      dr_sb_put(o, &ch, 1);
      dash = 0;
    } else if (!dash) {
      dr_sb_puts(o, "-");
      dash = 1;
    }
  }
}

static const char *html_css =
    "body{font-family:system-ui,-apple-system,'Segoe UI',Roboto,sans-serif;max-width:960px;"
    "margin:2em auto;padding:0 1em;color:#222;line-height:1.45}\n"
    "h1{border-bottom:2px solid #0072B2;padding-bottom:.2em}\n"
    "h2{margin-top:2em;border-bottom:1px solid #ccc;padding-bottom:.15em}\n"
    "table{border-collapse:collapse;margin:.8em 0;font-size:.92em}\n"
    "th,td{border:1px solid #ccc;padding:.25em .6em}\n"
    "th{background:#f0f4f8}\n"
    "td.r,th.r{text-align:right;font-variant-numeric:tabular-nums}\n"
    "figure{margin:1em 0}\n"
    "figure img{max-width:100%;height:auto;border:1px solid #ddd}\n"
    "figcaption{font-size:.9em;color:#555}\n"
    "pre{background:#f6f6f6;padding:.8em;overflow-x:auto;font-size:.85em}\n"
    "code{background:#f3f3f3;padding:0 .2em}\n"
    "details{margin:.8em 0}\n"
    "nav ul{columns:2;list-style:none;padding-left:0}\n";

/* the file as base64 into o; -1 when it cannot be read */
static int base64_file(dr_sbuf *o, const char *path) {
  static const char tab[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  FILE *f = fopen(path, "rb");
  if (!f) return -1;
  unsigned char in[3 * 1024];
  char out[4 * 1024];
  size_t n;
  while ((n = fread(in, 1, sizeof in, f)) > 0) {
    size_t k = 0;
    for (size_t i = 0; i < n; i += 3) {
      unsigned v = (unsigned)in[i] << 16 | (i + 1 < n ? (unsigned)in[i + 1] << 8 : 0) | (i + 2 < n ? in[i + 2] : 0);
      out[k++] = tab[v >> 18 & 63];
      out[k++] = tab[v >> 12 & 63];
      out[k++] = i + 1 < n ? tab[v >> 6 & 63] : '=';
      out[k++] = i + 2 < n ? tab[v & 63] : '=';
    }
    dr_sb_put(o, out, k);
    if (n < sizeof in) break; /* a short read is the end (sizeof in is a multiple of 3) */
  }
  int bad = ferror(f);
  fclose(f);
  return bad ? -1 : 0;
}

void dr_doc_render_html(const dr_doc *d, const char *title, const char *dir, dr_sbuf *o) {
  dr_sb_puts(o, "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>");
  html_esc(o, title, 0);
  dr_sb_printf(o, "</title>\n<style>\n%s</style>\n</head>\n<body>\n", html_css);
  /* table of contents of the level-2 headings */
  int ntoc = 0;
  for (size_t i = 0; i < d->n; i++)
    if (d->b[i].kind == DR_DOC_HEADING && d->b[i].level == 2) ntoc++;
  int toc_done = ntoc == 0;
  for (size_t i = 0; i < d->n; i++) {
    const dr_doc_block *b = &d->b[i];
    if (!toc_done && b->kind == DR_DOC_HEADING && b->level == 2) {
      dr_sb_puts(o, "<nav><ul>\n");
      for (size_t k = i; k < d->n; k++) {
        if (d->b[k].kind != DR_DOC_HEADING || d->b[k].level != 2) continue;
        dr_sb_puts(o, "<li><a href=\"#");
        html_id(o, d->b[k].text);
        dr_sb_puts(o, "\">");
        html_esc(o, d->b[k].text, 1);
        dr_sb_puts(o, "</a></li>\n");
      }
      dr_sb_puts(o, "</ul></nav>\n");
      toc_done = 1;
    }
    switch (b->kind) {
    case DR_DOC_HEADING:
      dr_sb_printf(o, "<h%d id=\"", b->level);
      html_id(o, b->text);
      dr_sb_puts(o, "\">");
      html_esc(o, b->text, 1);
      dr_sb_printf(o, "</h%d>\n", b->level);
      break;
    case DR_DOC_PARA:
      dr_sb_puts(o, "<p>");
      html_esc(o, b->text, 1);
      dr_sb_puts(o, "</p>\n");
      break;
    case DR_DOC_IMAGE:
      dr_sb_puts(o, "<figure><img data-file=\"");
      html_esc(o, b->aux, 0);
      dr_sb_puts(o, "\" src=\"");
      {
        char path[4096];
        snprintf(path, sizeof path, "%s/%s", dir ? dir : ".", b->aux);
        size_t mark = o->n;
        dr_sb_puts(o, "data:image/png;base64,");
        if (!dir || base64_file(o, path) != 0) { /* linked by name instead */
          o->n = mark;
          if (o->s) o->s[mark] = '\0';
          html_esc(o, b->aux, 0);
        }
      }
      dr_sb_printf(o, "\" width=\"%d\" height=\"%d\" alt=\"", b->width > 0 ? b->width : DR_REPORT_FIG_W,
                   b->height > 0 ? b->height : DR_REPORT_FIG_H);
      html_esc(o, b->text, 0);
      dr_sb_puts(o, "\"><figcaption>");
      html_esc(o, b->text, 1);
      dr_sb_puts(o, "</figcaption></figure>\n");
      break;
    case DR_DOC_CODE:
      dr_sb_puts(o, "<details><summary>");
      html_esc(o, b->aux[0] ? b->aux : "code", 1);
      dr_sb_puts(o, "</summary>\n<pre>");
      html_esc(o, b->text, 0);
      dr_sb_puts(o, "</pre>\n</details>\n");
      break;
    case DR_DOC_TABLE: {
      size_t nc = (size_t)b->ncols;
      if (nc == 0) break;
      dr_sb_puts(o, "<table>\n");
      for (size_t k = 0; k < b->ncells; k++) {
        size_t col = k % nc;
        int head = k < nc;
        if (col == 0) dr_sb_puts(o, "<tr>");
        dr_sb_printf(o, "<%s%s>", head ? "th" : "td", b->align[col] == 'r' ? " class=\"r\"" : "");
        html_esc(o, b->cells[k], 1);
        dr_sb_printf(o, "</%s>", head ? "th" : "td");
        if (col == nc - 1 || k + 1 == b->ncells) dr_sb_puts(o, "</tr>\n");
      }
      dr_sb_puts(o, "</table>\n");
      break;
    }
    }
  }
  dr_sb_puts(o, "</body>\n</html>\n");
}
