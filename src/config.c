/* config.c: reading YAML scenario files with libyaml and applying them to a dr_spec. */
#define _POSIX_C_SOURCE 200809L
#include "config.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <yaml.h>

#define DR_MAX_INCLUDE_DEPTH 8

static int add_entry(dr_config_doc *doc, const char *key, const char *value, const char *file,
                     int line, char *err, size_t errlen) {
  if (strlen(key) >= sizeof doc->e[0].key || strlen(value) >= sizeof doc->e[0].value) {
    snprintf(err, errlen, "%s:%d: key '%.60s': key or value too long", file, line, key);
    return -1;
  }
  if (doc->n == doc->cap) {
    int cap = doc->cap ? 2 * doc->cap : 64;
    dr_config_entry *e = realloc(doc->e, (size_t)cap * sizeof *e);
    if (!e) {
      snprintf(err, errlen, "%s: out of memory", file);
      return -1;
    }
    doc->e = e;
    doc->cap = cap;
  }
  dr_config_entry *e = &doc->e[doc->n++];
  snprintf(e->key, sizeof e->key, "%s", key);
  snprintf(e->value, sizeof e->value, "%s", value);
  snprintf(e->file, sizeof e->file, "%s", file);
  e->line = line;
  return 0;
}

static int read_file_text(const char *path, char **out, char *err, size_t errlen) {
  FILE *f = fopen(path, "rb");
  if (!f) {
    snprintf(err, errlen, "%s: cannot open config file: %s", path, strerror(errno));
    return -1;
  }
  size_t cap = 4096, n = 0;
  char *buf = malloc(cap);
  for (;;) {
    if (n + 1024 > cap) buf = realloc(buf, cap *= 2);
    size_t got = fread(buf + n, 1, cap - n - 1, f);
    n += got;
    if (got == 0) break;
  }
  fclose(f);
  buf[n] = '\0';
  *out = buf;
  return 0;
}

static int load_file(const char *path, dr_config_doc *doc, int depth, char *err, size_t errlen);

static void dir_of(const char *path, char *dir, size_t n) {
  snprintf(dir, n, "%s", path);
  char *slash = strrchr(dir, '/');
  if (slash) slash[1] = '\0';
  else dir[0] = '\0';
}

static int do_include(const char *from, const char *inc, int line, dr_config_doc *doc, int depth,
                      char *err, size_t errlen) {
  char dir[512], full[1024];
  if (inc[0] == '/') snprintf(full, sizeof full, "%s", inc);
  else {
    dir_of(from, dir, sizeof dir);
    snprintf(full, sizeof full, "%s%s", dir, inc);
  }
  if (depth >= DR_MAX_INCLUDE_DEPTH) {
    snprintf(err, errlen, "%s:%d: key 'include': value '%s': includes nested too deeply", from, line, inc);
    return -1;
  }
  int rc = load_file(full, doc, depth + 1, err, errlen);
  if (rc != 0 && strstr(err, "cannot open")) {
    char inner[512];
    snprintf(inner, sizeof inner, "%s", err);
    snprintf(err, errlen, "%s:%d: key 'include': value '%s': %s", from, line, inc, inner);
  }
  return rc;
}

/* walk a mapping node, flattening keys */
static int walk(yaml_document_t *ydoc, yaml_node_t *node, const char *prefix, const char *path,
                dr_config_doc *doc, int depth, char *err, size_t errlen) {
  int line = (int)node->start_mark.line + 1;
  if (node->type != YAML_MAPPING_NODE) {
    snprintf(err, errlen, "%s:%d: key '%s': expected a mapping of keys", path, line,
             prefix[0] ? prefix : "(top level)");
    return -1;
  }
  for (yaml_node_pair_t *p = node->data.mapping.pairs.start; p < node->data.mapping.pairs.top; p++) {
    yaml_node_t *kn = yaml_document_get_node(ydoc, p->key);
    yaml_node_t *vn = yaml_document_get_node(ydoc, p->value);
    int kline = (int)kn->start_mark.line + 1;
    if (kn->type != YAML_SCALAR_NODE) {
      snprintf(err, errlen, "%s:%d: keys must be plain names", path, kline);
      return -1;
    }
    char key[256];
    if (prefix[0]) snprintf(key, sizeof key, "%s.%s", prefix, (const char *)kn->data.scalar.value);
    else snprintf(key, sizeof key, "%s", (const char *)kn->data.scalar.value);
    if (!prefix[0] && strcmp(key, "include") == 0) {
      if (vn->type == YAML_SCALAR_NODE) {
        if (do_include(path, (const char *)vn->data.scalar.value, kline, doc, depth, err, errlen)) return -1;
      } else if (vn->type == YAML_SEQUENCE_NODE) {
        for (yaml_node_item_t *it = vn->data.sequence.items.start; it < vn->data.sequence.items.top; it++) {
          yaml_node_t *in = yaml_document_get_node(ydoc, *it);
          if (in->type != YAML_SCALAR_NODE) {
            snprintf(err, errlen, "%s:%d: key 'include': expected a path or a list of paths", path, kline);
            return -1;
          }
          if (do_include(path, (const char *)in->data.scalar.value, kline, doc, depth, err, errlen)) return -1;
        }
      } else {
        snprintf(err, errlen, "%s:%d: key 'include': expected a path or a list of paths", path, kline);
        return -1;
      }
      continue;
    }
    if (vn->type == YAML_MAPPING_NODE) {
      if (walk(ydoc, vn, key, path, doc, depth, err, errlen)) return -1;
    } else if (vn->type == YAML_SCALAR_NODE) {
      if (add_entry(doc, key, (const char *)vn->data.scalar.value, path, kline, err, errlen)) return -1;
    } else {
      char buf[512];
      size_t n = 0;
      buf[n++] = '[';
      for (yaml_node_item_t *it = vn->data.sequence.items.start; it < vn->data.sequence.items.top; it++) {
        yaml_node_t *in = yaml_document_get_node(ydoc, *it);
        if (in->type != YAML_SCALAR_NODE) {
          snprintf(err, errlen, "%s:%d: key '%s': expected a list of scalars", path, kline, key);
          return -1;
        }
        int w = snprintf(buf + n, sizeof buf - n, "%s%s", it == vn->data.sequence.items.start ? "" : ", ",
                         (const char *)in->data.scalar.value);
        if (w < 0 || (size_t)w >= sizeof buf - n - 1) {
          snprintf(err, errlen, "%s:%d: key '%s': list too long", path, kline, key);
          return -1;
        }
        n += (size_t)w;
      }
      buf[n++] = ']';
      buf[n] = '\0';
      if (add_entry(doc, key, buf, path, kline, err, errlen)) return -1;
    }
  }
  return 0;
}

static int load_file(const char *path, dr_config_doc *doc, int depth, char *err, size_t errlen) {
  char *text = NULL;
  if (read_file_text(path, &text, err, errlen)) return -1;
  yaml_parser_t parser;
  yaml_document_t ydoc;
  yaml_parser_initialize(&parser);
  yaml_parser_set_input_string(&parser, (const unsigned char *)text, strlen(text));
  int rc = 0;
  if (!yaml_parser_load(&parser, &ydoc)) {
    snprintf(err, errlen, "%s:%d: YAML syntax error: %s", path, (int)parser.problem_mark.line + 1,
             parser.problem ? parser.problem : "unknown");
    rc = -1;
  } else {
    yaml_node_t *root = yaml_document_get_root_node(&ydoc);
    if (root && !(root->type == YAML_SCALAR_NODE && root->data.scalar.length == 0))
      rc = walk(&ydoc, root, "", path, doc, depth, err, errlen);
    yaml_document_delete(&ydoc);
  }
  yaml_parser_delete(&parser);
  if (depth == 0 && rc == 0) doc->text = text;
  else free(text);
  return rc;
}

int dr_config_read(const char *path, dr_config_doc *doc, char *err, size_t errlen) {
  memset(doc, 0, sizeof *doc);
  if (load_file(path, doc, 0, err, errlen) != 0) {
    dr_config_free(doc);
    return -1;
  }
  return 0;
}

void dr_config_free(dr_config_doc *doc) {
  free(doc->e);
  free(doc->text);
  memset(doc, 0, sizeof *doc);
}

static int in_extra(const char *key, const char *const *extra) {
  if (!extra) return 0;
  size_t n = strcspn(key, ".");
  for (; *extra; extra++)
    if (strlen(*extra) == n && strncmp(*extra, key, n) == 0) return 1;
  return 0;
}

int dr_config_apply(const dr_config_doc *doc, dr_spec *spec, const char *const *extra, char *err,
                    size_t errlen) {
  for (int i = 0; i < doc->n; i++) {
    const dr_config_entry *e = &doc->e[i];
    if (in_extra(e->key, extra)) continue;
    char src[300];
    snprintf(src, sizeof src, "%s:%d", e->file, e->line);
    const dr_spec_key *k = dr_spec_find(e->key);
    if (!k) {
      snprintf(err, errlen, "%s: unknown key '%s' (value '%s'); `droprig config --keys` lists the keys",
               src, e->key, e->value);
      return -1;
    }
    if (dr_spec_set(spec, k, e->value, src, err, errlen)) return -1;
  }
  return 0;
}

int dr_config_apply_set(dr_spec *spec, const char *assignment, char *err, size_t errlen) {
  const char *eq = strchr(assignment, '=');
  if (!eq || eq == assignment) {
    snprintf(err, errlen, "--set '%s': expected key=value", assignment);
    return -1;
  }
  char key[128];
  size_t n = (size_t)(eq - assignment);
  if (n >= sizeof key) n = sizeof key - 1;
  memcpy(key, assignment, n);
  key[n] = '\0';
  const dr_spec_key *k = dr_spec_find(key);
  if (!k) {
    snprintf(err, errlen, "--set: unknown key '%s' (value '%s'); `droprig config --keys` lists the keys",
             key, eq + 1);
    return -1;
  }
  return dr_spec_set(spec, k, eq + 1, "--set", err, errlen);
}

int dr_config_load_spec(const char *path, const char *const *sets, int nsets, dr_spec *spec,
                        char *err, size_t errlen) {
  *spec = dr_default_spec();
  if (path) {
    dr_config_doc doc;
    if (dr_config_read(path, &doc, err, errlen)) return -1;
    int rc = dr_config_apply(&doc, spec, NULL, err, errlen);
    dr_config_free(&doc);
    if (rc) return -1;
  }
  for (int i = 0; i < nsets; i++)
    if (dr_config_apply_set(spec, sets[i], err, errlen)) return -1;
  return dr_spec_validate(spec, path ? path : "(defaults)", err, errlen);
}
