/* config.c: reading YAML scenario files with libyaml and applying them to a dr_spec. */
#define _POSIX_C_SOURCE 200809L
#include "config.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <yaml.h>

#define DR_MAX_INCLUDE_DEPTH 8
/* limits on what a config file may be: far above any real scenario, far below harm */
#define DR_CONFIG_MAX_BYTES ((size_t)1 << 20) /* 1 MiB per file */
#define DR_CONFIG_MAX_DEPTH 16                /* nested mappings / sequences */
#define DR_CONFIG_MAX_ENTRIES 20000           /* keys over a file and its includes */

static dr_rc add_entry(dr_config_doc *doc, const char *key, const char *value, const char *file,
                       int line, int load, char *err, size_t errlen) {
  if (strlen(key) >= sizeof doc->e[0].key || strlen(value) >= sizeof doc->e[0].value) {
    snprintf(err, errlen, "%s:%d: key '%.60s': key or value too long", file, line, key);
    return DR_BAD_INPUT;
  }
  /* a key twice in one file is a mistake (an include's keys may be overridden) */
  for (int i = 0; i < doc->n; i++)
    if (doc->e[i].load == load && strcmp(doc->e[i].key, key) == 0) {
      snprintf(err, errlen, "%s:%d: key '%s': given twice in this file (first at line %d)", file, line, key,
               doc->e[i].line);
      return DR_BAD_INPUT;
    }
  if (doc->n >= DR_CONFIG_MAX_ENTRIES) {
    snprintf(err, errlen, "%s:%d: key '%.60s': more than %d keys", file, line, key, DR_CONFIG_MAX_ENTRIES);
    return DR_BAD_INPUT;
  }
  if (doc->n == doc->cap) {
    int cap = doc->cap ? 2 * doc->cap : 64;
    dr_config_entry *e = realloc(doc->e, (size_t)cap * sizeof *e);
    if (!e) {
      snprintf(err, errlen, "%s: out of memory", file);
      return DR_FAIL;
    }
    doc->e = e;
    doc->cap = cap;
  }
  dr_config_entry *e = &doc->e[doc->n++];
  snprintf(e->key, sizeof e->key, "%s", key);
  snprintf(e->value, sizeof e->value, "%s", value);
  snprintf(e->file, sizeof e->file, "%s", file);
  e->line = line;
  e->load = load;
  return 0;
}

/* config.h: directories, devices (/dev/zero) and FIFOs are refused before anything is read */
dr_rc dr_read_text_file(const char *path, const char *what, char **out, size_t *len, char *err, size_t errlen) {
  *out = NULL;
  int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC); /* O_NONBLOCK: a FIFO must not hang */
  if (fd < 0) {
    snprintf(err, errlen, "%s: cannot open %s: %s", path, what, strerror(errno));
    return DR_BAD_INPUT;
  }
  struct stat st;
  if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    snprintf(err, errlen, "%s: cannot open %s: %s", path, what,
             S_ISDIR(st.st_mode) ? "is a directory" : "not a regular file (a device, FIFO or socket)");
    close(fd);
    return DR_BAD_INPUT;
  }
  if ((size_t)st.st_size > DR_CONFIG_MAX_BYTES) {
    snprintf(err, errlen, "%s: %s is %lld bytes, more than the %zu allowed", path, what,
             (long long)st.st_size, DR_CONFIG_MAX_BYTES);
    close(fd);
    return DR_BAD_INPUT;
  }
  size_t cap = (size_t)st.st_size + 2, n = 0;
  char *buf = malloc(cap);
  if (!buf) {
    snprintf(err, errlen, "%s: out of memory", path);
    close(fd);
    return DR_FAIL;
  }
  for (;;) { /* the file may grow while read: never past the limit */
    ssize_t got = read(fd, buf + n, cap - n - 1);
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) {
      snprintf(err, errlen, "%s: cannot read %s: %s", path, what, strerror(errno));
      free(buf);
      close(fd);
      return DR_BAD_INPUT;
    }
    if (got == 0) break;
    n += (size_t)got;
    if (n > DR_CONFIG_MAX_BYTES) {
      snprintf(err, errlen, "%s: %s is more than the %zu bytes allowed", path, what, DR_CONFIG_MAX_BYTES);
      free(buf);
      close(fd);
      return DR_BAD_INPUT;
    }
    if (n + 1 == cap) {
      char *b = realloc(buf, cap *= 2);
      if (!b) {
        snprintf(err, errlen, "%s: out of memory", path);
        free(buf);
        close(fd);
        return DR_FAIL;
      }
      buf = b;
    }
  }
  close(fd);
  buf[n] = '\0';
  const char *nul = memchr(buf, '\0', n);
  if (nul) {
    int line = 1;
    for (const char *p = buf; p < nul; p++) line += *p == '\n';
    snprintf(err, errlen, "%s:%d: the file holds a NUL byte (not a YAML text file)", path, line);
    free(buf);
    return DR_BAD_INPUT;
  }
  *out = buf;
  *len = n;
  return 0;
}

/* the dotted key at the parser's position, for messages */
typedef struct ev_frame {
  int is_map, want_key;
  char key[128];
} ev_frame;

static void frame_path(const ev_frame *st, int depth, char *buf, size_t n) {
  size_t used = 0;
  buf[0] = '\0';
  for (int i = 0; i < depth && used < n; i++) {
    if (!st[i].is_map || !st[i].key[0] || (i == depth - 1 && st[i].want_key)) continue;
    used += (size_t)snprintf(buf + used, n - used, "%s%s", used ? "." : "", st[i].key);
  }
  if (!buf[0]) snprintf(buf, n, "(top level)");
}

/* one pass over the YAML events before the document is built: aliases (a recursive alias
 * or an alias bomb would make the walk loop or explode), nesting depth and a second
 * document are refused, each naming file:line and the key */
static dr_rc check_events(const char *text, size_t len, const char *path, char *err, size_t errlen) {
  yaml_parser_t p;
  if (!yaml_parser_initialize(&p)) {
    snprintf(err, errlen, "%s: out of memory", path);
    return DR_FAIL;
  }
  yaml_parser_set_input_string(&p, (const unsigned char *)text, len);
  ev_frame st[DR_CONFIG_MAX_DEPTH + 1];
  int depth = 0, docs = 0, done = 0;
  dr_rc rc = DR_OK;
  char key[256];
  while (!done && rc == DR_OK) {
    yaml_event_t ev;
    if (!yaml_parser_parse(&p, &ev)) {
      frame_path(st, depth, key, sizeof key);
      if (p.error == YAML_MEMORY_ERROR) snprintf(err, errlen, "%s: out of memory", path);
      else snprintf(err, errlen, "%s:%d: key '%s': YAML syntax error: %s", path, (int)p.problem_mark.line + 1, key,
               p.problem ? p.problem : "unknown");
      rc = p.error == YAML_MEMORY_ERROR ? DR_FAIL : DR_BAD_INPUT;
      break;
    }
    int line = (int)ev.start_mark.line + 1;
    ev_frame *top = depth > 0 ? &st[depth - 1] : NULL;
    switch (ev.type) {
      case YAML_STREAM_END_EVENT: done = 1; break;
      case YAML_DOCUMENT_START_EVENT:
        if (++docs > 1) {
          snprintf(err, errlen, "%s:%d: a second YAML document ('---'): a config file is one mapping", path, line);
          rc = DR_BAD_INPUT;
        }
        break;
      case YAML_ALIAS_EVENT:
        frame_path(st, depth, key, sizeof key);
        snprintf(err, errlen, "%s:%d: key '%s': YAML aliases (*%s) are not supported; write the value out", path,
                 line, key, ev.data.alias.anchor ? (const char *)ev.data.alias.anchor : "");
        rc = DR_BAD_INPUT;
        break;
      case YAML_SCALAR_EVENT:
        if (top && top->is_map) {
          if (top->want_key) snprintf(top->key, sizeof top->key, "%s", (const char *)ev.data.scalar.value);
          top->want_key = !top->want_key;
        }
        break;
      case YAML_MAPPING_START_EVENT:
      case YAML_SEQUENCE_START_EVENT:
        if (depth >= DR_CONFIG_MAX_DEPTH) {
          frame_path(st, depth, key, sizeof key);
          snprintf(err, errlen, "%s:%d: key '%s': nested more than %d levels deep", path, line, key,
                   DR_CONFIG_MAX_DEPTH);
          rc = DR_BAD_INPUT;
          break;
        }
        if (top && top->is_map && top->want_key) {
          frame_path(st, depth, key, sizeof key);
          snprintf(err, errlen, "%s:%d: key '%s': keys must be plain names, not %s", path, line, key,
                   ev.type == YAML_MAPPING_START_EVENT ? "mappings" : "lists");
          rc = DR_BAD_INPUT;
          break;
        }
        st[depth].is_map = ev.type == YAML_MAPPING_START_EVENT;
        st[depth].want_key = 1;
        st[depth].key[0] = '\0';
        depth++;
        break;
      case YAML_MAPPING_END_EVENT:
      case YAML_SEQUENCE_END_EVENT:
        if (depth > 0) depth--;
        if (depth > 0 && st[depth - 1].is_map) st[depth - 1].want_key = 1;
        break;
      default: break;
    }
    yaml_event_delete(&ev);
  }
  yaml_parser_delete(&p);
  return rc;
}

static dr_rc load_file(const char *path, dr_config_doc *doc, int depth, char *err, size_t errlen);

static void dir_of(const char *path, char *dir, size_t n) {
  snprintf(dir, n, "%s", path);
  char *slash = strrchr(dir, '/');
  if (slash) slash[1] = '\0';
  else dir[0] = '\0';
}

static dr_rc do_include(const char *from, const char *inc, int line, dr_config_doc *doc, int depth,
                        char *err, size_t errlen) {
  char dir[512], full[1024];
  if (inc[0] == '/') snprintf(full, sizeof full, "%s", inc);
  else {
    dir_of(from, dir, sizeof dir);
    snprintf(full, sizeof full, "%s%s", dir, inc);
  }
  if (depth >= DR_MAX_INCLUDE_DEPTH) {
    snprintf(err, errlen, "%s:%d: key 'include': value '%s': includes nested too deeply", from, line, inc);
    return DR_BAD_INPUT;
  }
  dr_rc rc = load_file(full, doc, depth + 1, err, errlen);
  if (rc != DR_OK && strstr(err, "cannot open")) {
    char inner[512];
    snprintf(inner, sizeof inner, "%s", err);
    snprintf(err, errlen, "%s:%d: key 'include': value '%s': %s", from, line, inc, inner);
  }
  return rc;
}

/* walk a mapping node, flattening keys */
static dr_rc walk(yaml_document_t *ydoc, yaml_node_t *node, const char *prefix, const char *path,
                  dr_config_doc *doc, int depth, int load, int allow_include, char *err, size_t errlen) {
  int line = (int)node->start_mark.line + 1;
  if (node->type != YAML_MAPPING_NODE) {
    snprintf(err, errlen, "%s:%d: key '%s': expected a mapping of keys", path, line,
             prefix[0] ? prefix : "(top level)");
    return DR_BAD_INPUT;
  }
  for (yaml_node_pair_t *p = node->data.mapping.pairs.start; p < node->data.mapping.pairs.top; p++) {
    yaml_node_t *kn = yaml_document_get_node(ydoc, p->key);
    yaml_node_t *vn = yaml_document_get_node(ydoc, p->value);
    int kline = (int)kn->start_mark.line + 1;
    if (kn->type != YAML_SCALAR_NODE) {
      snprintf(err, errlen, "%s:%d: keys must be plain names", path, kline);
      return DR_BAD_INPUT;
    }
    char key[256];
    if (prefix[0]) snprintf(key, sizeof key, "%s.%s", prefix, (const char *)kn->data.scalar.value);
    else snprintf(key, sizeof key, "%s", (const char *)kn->data.scalar.value);
    if (!prefix[0] && strcmp(key, "include") == 0) {
      if (!allow_include) {
        snprintf(err, errlen, "%s:%d: key 'include': not allowed here (a stored text names no files)", path, kline);
        return DR_BAD_INPUT;
      }
      if (vn->type == YAML_SCALAR_NODE) {
        dr_rc rc = do_include(path, (const char *)vn->data.scalar.value, kline, doc, depth, err, errlen);
        if (rc) return rc;
      } else if (vn->type == YAML_SEQUENCE_NODE) {
        for (yaml_node_item_t *it = vn->data.sequence.items.start; it < vn->data.sequence.items.top; it++) {
          yaml_node_t *in = yaml_document_get_node(ydoc, *it);
          if (in->type != YAML_SCALAR_NODE) {
            snprintf(err, errlen, "%s:%d: key 'include': expected a path or a list of paths", path, kline);
            return DR_BAD_INPUT;
          }
          dr_rc rc = do_include(path, (const char *)in->data.scalar.value, kline, doc, depth, err, errlen);
          if (rc) return rc;
        }
      } else {
        snprintf(err, errlen, "%s:%d: key 'include': expected a path or a list of paths", path, kline);
        return DR_BAD_INPUT;
      }
      continue;
    }
    if (vn->type == YAML_MAPPING_NODE) {
      dr_rc rc = walk(ydoc, vn, key, path, doc, depth, load, allow_include, err, errlen);
      if (rc) return rc;
    } else if (vn->type == YAML_SCALAR_NODE) {
      dr_rc rc = add_entry(doc, key, (const char *)vn->data.scalar.value, path, kline, load, err, errlen);
      if (rc) return rc;
    } else {
      char buf[512];
      size_t n = 0;
      buf[n++] = '[';
      for (yaml_node_item_t *it = vn->data.sequence.items.start; it < vn->data.sequence.items.top; it++) {
        yaml_node_t *in = yaml_document_get_node(ydoc, *it);
        if (in->type != YAML_SCALAR_NODE) {
          snprintf(err, errlen, "%s:%d: key '%s': expected a list of scalars", path, kline, key);
          return DR_BAD_INPUT;
        }
        int w = snprintf(buf + n, sizeof buf - n, "%s%s", it == vn->data.sequence.items.start ? "" : ", ",
                         (const char *)in->data.scalar.value);
        if (w < 0 || (size_t)w >= sizeof buf - n - 1) {
          snprintf(err, errlen, "%s:%d: key '%s': list too long", path, kline, key);
          return DR_BAD_INPUT;
        }
        n += (size_t)w;
      }
      buf[n++] = ']';
      buf[n] = '\0';
      dr_rc rc = add_entry(doc, key, buf, path, kline, load, err, errlen);
      if (rc) return rc;
    }
  }
  return 0;
}

/* parses text (owned: kept as doc->text for the top file, else freed) read from path */
static dr_rc load_text(const char *path, char *text, size_t len, dr_config_doc *doc, int depth, int allow_include,
                       char *err, size_t errlen) {
  dr_rc rc = check_events(text, len, path, err, errlen);
  if (rc) {
    free(text);
    return rc;
  }
  int load = ++doc->nloads;
  yaml_parser_t parser;
  yaml_document_t ydoc;
  if (!yaml_parser_initialize(&parser)) {
    snprintf(err, errlen, "%s: out of memory", path);
    free(text);
    return DR_FAIL;
  }
  yaml_parser_set_input_string(&parser, (const unsigned char *)text, len);
  if (!yaml_parser_load(&parser, &ydoc)) {
    if (parser.error == YAML_MEMORY_ERROR) snprintf(err, errlen, "%s: out of memory", path);
    else snprintf(err, errlen, "%s:%d: YAML syntax error: %s", path, (int)parser.problem_mark.line + 1,
             parser.problem ? parser.problem : "unknown");
    rc = parser.error == YAML_MEMORY_ERROR ? DR_FAIL : DR_BAD_INPUT;
  } else {
    yaml_node_t *root = yaml_document_get_root_node(&ydoc);
    if (root && !(root->type == YAML_SCALAR_NODE && root->data.scalar.length == 0))
      rc = walk(&ydoc, root, "", path, doc, depth, load, allow_include, err, errlen);
    yaml_document_delete(&ydoc);
  }
  yaml_parser_delete(&parser);
  if (depth == 0 && rc == DR_OK) doc->text = text;
  else free(text);
  return rc;
}

static dr_rc load_file(const char *path, dr_config_doc *doc, int depth, char *err, size_t errlen) {
  char *text = NULL;
  size_t len = 0;
  dr_rc rc = dr_read_text_file(path, "config file", &text, &len, err, errlen);
  if (rc) return rc;
  return load_text(path, text, len, doc, depth, 1, err, errlen);
}

dr_rc dr_config_read(const char *path, dr_config_doc *doc, char *err, size_t errlen) {
  memset(doc, 0, sizeof *doc);
  dr_rc rc = load_file(path, doc, 0, err, errlen);
  if (rc) dr_config_free(doc);
  return rc;
}

dr_rc dr_config_read_text(const char *name, const char *text, dr_config_doc *doc, char *err, size_t errlen) {
  memset(doc, 0, sizeof *doc);
  size_t len = strlen(text);
  if (len > DR_CONFIG_MAX_BYTES) {
    snprintf(err, errlen, "%s: text is %zu bytes, more than the %zu allowed", name, len, DR_CONFIG_MAX_BYTES);
    return DR_BAD_INPUT;
  }
  char *copy = malloc(len + 1);
  if (!copy) {
    snprintf(err, errlen, "%s: out of memory", name);
    return DR_FAIL;
  }
  memcpy(copy, text, len + 1);
  dr_rc rc = load_text(name, copy, len, doc, 0, 0, err, errlen);
  if (rc) dr_config_free(doc);
  return rc;
}

void dr_config_free(dr_config_doc *doc) {
  free(doc->e);
  free(doc->text);
  memset(doc, 0, sizeof *doc);
}

/* a text key: a path (rig.vehicle, rig.urdf) relative to the directory of `from` (the file that
 * names it; NULL: the working directory) is stored absolute, so a campaign's stored config
 * names the same file from anywhere */
static dr_rc set_key(dr_spec *spec, const dr_spec_key *k, const char *value, const char *from, const char *src,
                     char *err, size_t errlen) {
  if (k->kind != DR_KIND_S || !k->path || !value[0]) return dr_spec_set(spec, k, value, src, err, errlen);
  char dir[512], rel[1024], cwd[PATH_MAX], full[DR_SPEC_TEXT_MAX + 8];
  dir_of(from ? from : "", dir, sizeof dir);
  int n = snprintf(rel, sizeof rel, "%s%s", value[0] == '/' ? "" : dir, value);
  if (n >= 0 && (size_t)n < sizeof rel && rel[0] != '/')
    n = getcwd(cwd, sizeof cwd) ? snprintf(full, sizeof full, "%s/%s", cwd, rel) : -1;
  else if (n >= 0 && (size_t)n < sizeof rel)
    n = snprintf(full, sizeof full, "%s", rel);
  if (n < 0 || (size_t)n >= DR_SPEC_TEXT_MAX) {
    snprintf(err, errlen, "%s: key '%s': value '%s': the path is longer than %d bytes (or the working directory is unknown)",
             src, k->key, value, DR_SPEC_TEXT_MAX - 1);
    return DR_BAD_INPUT;
  }
  return dr_spec_set(spec, k, full, src, err, errlen);
}

static int in_extra(const char *key, const char *const *extra) {
  if (!extra) return 0;
  size_t n = strcspn(key, ".");
  for (; *extra; extra++)
    if (strlen(*extra) == n && strncmp(*extra, key, n) == 0) return 1;
  return 0;
}

dr_rc dr_config_apply(const dr_config_doc *doc, dr_spec *spec, const char *const *extra, char *err,
                      size_t errlen) {
  for (int i = 0; i < doc->n; i++) {
    const dr_config_entry *e = &doc->e[i];
    if (in_extra(e->key, extra)) continue;
    char src[300];
    snprintf(src, sizeof src, "%s:%d", e->file, e->line);
    const dr_spec_key *k = dr_spec_find(e->key);
    if (!k) {
      const char *near = dr_spec_nearest_key(e->key);
      snprintf(err, errlen, "%s: unknown key '%s' (value '%s');%s%s%s `droprig config --keys` lists the keys",
               src, e->key, e->value, near ? " did you mean '" : "", near ? near : "", near ? "'?" : "");
      return DR_BAD_INPUT;
    }
    dr_rc rc = set_key(spec, k, e->value, e->file, src, err, errlen);
    if (rc) return rc;
  }
  return 0;
}

dr_rc dr_config_apply_set(dr_spec *spec, const char *assignment, char *err, size_t errlen) {
  const char *eq = strchr(assignment, '=');
  if (!eq || eq == assignment) {
    snprintf(err, errlen, "--set '%s': expected key=value", assignment);
    return DR_BAD_INPUT;
  }
  char key[128];
  size_t n = (size_t)(eq - assignment);
  if (n >= sizeof key) n = sizeof key - 1;
  memcpy(key, assignment, n);
  key[n] = '\0';
  const dr_spec_key *k = dr_spec_find(key);
  if (!k) {
    const char *near = dr_spec_nearest_key(key);
    snprintf(err, errlen, "--set: unknown key '%s' (value '%s');%s%s%s `droprig config --keys` lists the keys", key,
             eq + 1, near ? " did you mean '" : "", near ? near : "", near ? "'?" : "");
    return DR_BAD_INPUT;
  }
  return set_key(spec, k, eq + 1, NULL, "--set", err, errlen);
}

/* the entry that last set key (or one of its components key.x/y/z), or NULL */
static const dr_config_entry *last_entry(const dr_config_doc *doc, const char *key, size_t klen) {
  for (int i = doc->n - 1; i >= 0; i--) {
    const char *k = doc->e[i].key;
    if (strncmp(k, key, klen) == 0 && (k[klen] == '\0' || k[klen] == '.')) return &doc->e[i];
  }
  return NULL;
}

void dr_config_locate_error(const dr_config_doc *doc, const char *path, char *err, size_t errlen) {
  size_t pl = strlen(path);
  if (strncmp(err, path, pl) != 0 || strncmp(err + pl, ": ", 2) != 0) return;
  /* the first key named in the message that the file sets */
  const dr_config_entry *e = NULL;
  for (const char *p = err; !e && (p = strstr(p, "key '")) != NULL; p += 5) {
    const char *k = p + 5, *q = strchr(k, '\'');
    if (q) e = last_entry(doc, k, (size_t)(q - k));
  }
  for (const char *p = err + pl; !e && *p; p++) { /* "... below controller.latch_in = ..." */
    if (p[-1] != ' ' || !(*p >= 'a' && *p <= 'z')) continue;
    size_t n = strspn(p, "abcdefghijklmnopqrstuvwxyz_.0123456789");
    if (n > 2 && memchr(p, '.', n) && p[n - 1] != '.') e = last_entry(doc, p, n);
  }
  if (!e) return;
  char rest[1024];
  snprintf(rest, sizeof rest, "%s", err + pl + 2);
  snprintf(err, errlen, "%s:%d: %s", e->file, e->line, rest);
}

/* the value an assignment list gives key (the last one), or NULL */
static const char *set_value(const char *const *sets, int nsets, const char *key, size_t klen) {
  const char *v = NULL;
  for (int i = 0; i < nsets; i++)
    if (!strncmp(sets[i], key, klen) && sets[i][klen] == '=') v = sets[i] + klen + 1;
  return v;
}

/* a validation error names its first key ("SRC: key 'K': ...") and, for a check across keys, the
 * others as dotted words. When K is not one the user gave but another named key is (--set first, it
 * is applied last, then the file), the message is put to that key: "--set: key 'K2': value 'V2'
 * conflicts: ..." so the value the user typed is the one blamed; a K given by --set is said to come from --set. */
static void blame_user_key(const dr_config_doc *doc, const char *const *sets, int nsets, char *err, size_t errlen) {
  const char *p = strstr(err, ": key '");
  if (!p) return;
  const char *k = p + 7, *q = strchr(k, '\'');
  if (!q) return;
  size_t kl = (size_t)(q - k);
  if (set_value(sets, nsets, k, kl)) { /* K is the user's, given last by --set: say so */
    char rest[1024];
    snprintf(rest, sizeof rest, "%s", p + 2);
    snprintf(err, errlen, "--set: %s", rest);
    return;
  }
  if (doc && last_entry(doc, k, kl)) return; /* K is the file's: dr_config_locate_error names its line */
  const char *src = NULL, *val = NULL;
  char key[128] = "", where[300] = "";
  for (const char *w = q + 1; *w && !src; w++) { /* the other dotted keys the message names */
    if (!(w[-1] == ' ' || w[-1] == '(' || w[-1] == '\'') || !(*w >= 'a' && *w <= 'z')) continue;
    size_t n = strspn(w, "abcdefghijklmnopqrstuvwxyz_.0123456789");
    while (n > 0 && w[n - 1] == '.') n--;
    if (n < 3 || !memchr(w, '.', n) || n >= sizeof key || !dr_spec_find_n(w, n)) continue;
    const dr_config_entry *e = doc ? last_entry(doc, w, n) : NULL;
    if ((val = set_value(sets, nsets, w, n))) src = "--set";
    else if (e) {
      snprintf(where, sizeof where, "%s:%d", e->file, e->line);
      src = where;
      val = e->value;
    }
    if (src) {
      memcpy(key, w, n);
      key[n] = '\0';
    }
  }
  if (!src) return;
  char rest[1024], first[128], v[512];
  snprintf(rest, sizeof rest, "%s", p + 2);
  snprintf(first, sizeof first, "%.*s", (int)(kl < sizeof first ? kl : sizeof first - 1), k);
  snprintf(v, sizeof v, "%s", val);
  snprintf(err, errlen, "%s: key '%s': value '%s' conflicts with %s (its default): %s", src, key, v, first, rest);
}

static dr_rc load_spec(const char *path, const char *const *sets, int nsets, dr_spec *spec, int runnable, char *err,
                       size_t errlen) {
  *spec = dr_default_spec();
  dr_config_doc doc;
  memset(&doc, 0, sizeof doc);
  dr_rc rc = DR_OK;
  if (path) {
    if ((rc = dr_config_read(path, &doc, err, errlen)) != DR_OK) return rc;
    if ((rc = dr_config_apply(&doc, spec, NULL, err, errlen)) != DR_OK) {
      dr_config_free(&doc);
      return rc;
    }
  }
  for (int i = 0; i < nsets && rc == DR_OK; i++) rc = dr_config_apply_set(spec, sets[i], err, errlen);
  const char *src = path ? path : "(defaults)";
  if (rc == DR_OK && ((rc = dr_spec_validate(spec, src, err, errlen)) != DR_OK ||
                      (runnable && (rc = dr_spec_check_runnable(spec, src, err, errlen)) != DR_OK))) {
    blame_user_key(path ? &doc : NULL, sets, nsets, err, errlen);
    if (path) dr_config_locate_error(&doc, path, err, errlen);
  }
  dr_config_free(&doc);
  return rc;
}

dr_rc dr_config_load_spec(const char *path, const char *const *sets, int nsets, dr_spec *spec, char *err,
                          size_t errlen) {
  return load_spec(path, sets, nsets, spec, 0, err, errlen);
}

dr_rc dr_config_load_trial_spec(const char *path, const char *const *sets, int nsets, dr_spec *spec, char *err,
                                size_t errlen) {
  return load_spec(path, sets, nsets, spec, 1, err, errlen);
}
