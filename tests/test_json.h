/* test_json.h — a strict JSON reader for the tests (RFC 8259 grammar,
 * written from the RFC, independent of the program's writer): tj_valid()
 * accepts exactly one JSON value with only whitespace around it; tj_string()
 * finds a top-level object member's string value and decodes its escapes.
 * Header-only, static inline functions. */
#ifndef TEST_JSON_H
#define TEST_JSON_H

#include <stdlib.h>
#include <string.h>

static inline const char *tj_ws(const char *p)
{
  while (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r')
    p++;
  return p;
}

static inline int tj_hex(int c)
{
  if (c >= '0' && c <= '9')
    return c - '0';
  if (c >= 'a' && c <= 'f')
    return c - 'a' + 10;
  if (c >= 'A' && c <= 'F')
    return c - 'A' + 10;
  return -1;
}

/* A string at p (p at the opening quote): the end past the closing quote or
 * NULL.  out (optional, cap bytes): the decoded bytes, \u00XX as one byte
 * (the writer escapes only control characters), other \u escapes as '?'. */
static inline const char *tj_str(const char *p, char *out, size_t cap)
{
  size_t n = 0;
  if (*p != '"')
    return NULL;
  for (p++;; p++) {
    unsigned char c = (unsigned char)*p;
    int v = -1;
    if (c == '"')
      break;
    if (c < 0x20)
      return NULL; /* control characters must be escaped (also the NUL end) */
    if (c == '\\') {
      p++;
      switch (*p) {
      case '"': v = '"'; break;
      case '\\': v = '\\'; break;
      case '/': v = '/'; break;
      case 'b': v = '\b'; break;
      case 'f': v = '\f'; break;
      case 'n': v = '\n'; break;
      case 'r': v = '\r'; break;
      case 't': v = '\t'; break;
      case 'u': {
        int u = 0;
        for (int k = 1; k <= 4; k++) {
          const int h = tj_hex((unsigned char)p[k]);
          if (h < 0)
            return NULL;
          u = 16 * u + h;
        }
        p += 4;
        v = u < 0x100 ? u : '?';
        break;
      }
      default: return NULL;
      }
    } else {
      v = c;
    }
    if (out && n + 1 < cap)
      out[n++] = (char)v;
  }
  if (out && cap)
    out[n] = 0;
  return p + 1;
}

static inline const char *tj_num(const char *p)
{
  if (*p == '-')
    p++;
  if (*p == '0')
    p++;
  else if (*p >= '1' && *p <= '9')
    while (*p >= '0' && *p <= '9')
      p++;
  else
    return NULL;
  if (*p == '.') {
    p++;
    if (!(*p >= '0' && *p <= '9'))
      return NULL;
    while (*p >= '0' && *p <= '9')
      p++;
  }
  if (*p == 'e' || *p == 'E') {
    p++;
    if (*p == '+' || *p == '-')
      p++;
    if (!(*p >= '0' && *p <= '9'))
      return NULL;
    while (*p >= '0' && *p <= '9')
      p++;
  }
  return p;
}

/* An object member's key at p (whitespace first): `"key" :`, the key
 * decoded into k (optional, kcap bytes); the end past the colon, or NULL. */
static inline const char *tj_key(const char *p, char *k, size_t kcap)
{
  p = tj_str(tj_ws(p), k, kcap);
  if (!p)
    return NULL;
  p = tj_ws(p);
  return *p == ':' ? p + 1 : NULL;
}

static inline const char *tj_value(const char *p, int depth)
{
  p = tj_ws(p);
  if (depth > 64)
    return NULL;
  if (*p == '{' || *p == '[') {
    const char close = *p == '{' ? '}' : ']';
    const int obj = *p == '{';
    p = tj_ws(p + 1);
    if (*p == close)
      return p + 1;
    for (;;) {
      if (obj && !(p = tj_key(p, NULL, 0)))
        return NULL;
      p = tj_value(p, depth + 1);
      if (!p)
        return NULL;
      p = tj_ws(p);
      if (*p == close)
        return p + 1;
      if (*p != ',')
        return NULL;
      p++;
    }
  }
  if (*p == '"')
    return tj_str(p, NULL, 0);
  if (!strncmp(p, "true", 4))
    return p + 4;
  if (!strncmp(p, "false", 5))
    return p + 5;
  if (!strncmp(p, "null", 4))
    return p + 4;
  return tj_num(p);
}

/* 1 when s is exactly one JSON value (whitespace around it allowed). */
static inline int tj_valid(const char *s)
{
  const char *e = s ? tj_value(s, 0) : NULL;
  return e && *tj_ws(e) == 0;
}

/* The decoded string value of the top-level object member `key` of a valid
 * document s into out; 0, or -1 when s is not an object or has no such
 * string member. */
static inline int tj_string(const char *s, const char *key, char *out, size_t cap)
{
  const char *p = tj_ws(s);
  if (*p != '{')
    return -1;
  p = tj_ws(p + 1);
  char k[256];
  while (*p == '"') {
    p = tj_key(p, k, sizeof k);
    if (!p)
      return -1;
    p = tj_ws(p);
    if (!strcmp(k, key) && *p == '"')
      return tj_str(p, out, cap) ? 0 : -1;
    p = tj_value(p, 1);
    if (!p)
      return -1;
    p = tj_ws(p);
    if (*p != ',')
      return -1;
    p = tj_ws(p + 1);
  }
  return -1;
}

#endif
