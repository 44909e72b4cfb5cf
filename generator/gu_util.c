/* realpath (gu_out_open) is XSI */
#define _XOPEN_SOURCE 700
#include "gu_util.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <time.h>
#include <unistd.h>

uint64_t gu_fnv1a(uint64_t h, const void *data, size_t len)
{
  const unsigned char *p = data;
  for (size_t i = 0; i < len; i++) {
    h ^= p[i];
    h *= 0x100000001b3ull;
  }
  return h;
}

/* What path names, following links: OUT_NONE (nothing), OUT_FILE (a regular
 * file), OUT_STREAM (a terminal, pipe, device...), or -1 with errno set (a
 * directory: EISDIR; or stat's error). */
enum { OUT_NONE, OUT_FILE, OUT_STREAM };
static int out_kind(const char *path)
{
  struct stat st;
  if (stat(path, &st) != 0)
    return errno == ENOENT ? OUT_NONE : -1;
  if (S_ISDIR(st.st_mode)) {
    errno = EISDIR;
    return -1;
  }
  return S_ISREG(st.st_mode) ? OUT_FILE : OUT_STREAM;
}

/* The directory part of path into dir ("." without one, "/" for a file in
 * the root); returns the file name's start, or NULL (ENAMETOOLONG). */
static const char *split_dir(const char *path, char *dir, size_t n)
{
  const char *slash = strrchr(path, '/');
  if (!slash) {
    snprintf(dir, n, ".");
    return path;
  }
  if ((size_t)(slash - path) >= n) {
    errno = ENAMETOOLONG;
    return NULL;
  }
  snprintf(dir, n, "%.*s", slash == path ? 1 : (int)(slash - path), path);
  return slash + 1;
}

/* The temporary files being written (gu_out's and the plots'), for the
 * cleanup handler (gu_cleanup_arm): a slot's path is complete before its
 * flag is set, and the flag cleared before the slot is reused. */
#define GU_MAXTMP 64 /* far more than any run has open at once */
static char g_tmp[GU_MAXTMP][1200];
static volatile sig_atomic_t g_tmp_on[GU_MAXTMP];
_Static_assert(sizeof(((gu_out *)0)->tmp) <= sizeof g_tmp[0], "a gu_out temp name fits a slot");

void gu_tmp_register(const char *path)
{
  for (int i = 0; i < GU_MAXTMP; i++)
    if (!g_tmp_on[i]) {
      snprintf(g_tmp[i], sizeof g_tmp[i], "%s", path);
      g_tmp_on[i] = 1;
      return;
    }
}

void gu_tmp_unregister(const char *path)
{
  for (int i = 0; i < GU_MAXTMP; i++)
    if (g_tmp_on[i] && !strcmp(g_tmp[i], path))
      g_tmp_on[i] = 0;
}

int gu_out_open(gu_out *o, const char *path)
{
  memset(o, 0, sizeof *o);
  if (strlen(path) >= sizeof o->path) {
    errno = ENAMETOOLONG;
    return -1;
  }
  const int kind = out_kind(path);
  if (kind < 0)
    return -1;
  if (kind == OUT_STREAM) {
    /* a terminal, pipe or device (/dev/stdout, /dev/null): written in place
       as a stream; a rename would replace the device node itself */
    strcpy(o->path, path);
    o->f = fopen(path, "wb");
    return o->f ? 0 : -1;
  }
  strcpy(o->path, path);
  struct stat lst;
  char *real = NULL;
  if (kind == OUT_FILE && lstat(path, &lst) == 0 && S_ISLNK(lst.st_mode) &&
      (real = realpath(path, NULL))) {
    /* a symbolic link to a file: replace the file it names, not the link */
    const int fits = strlen(real) < sizeof o->path;
    if (fits)
      strcpy(o->path, real);
    free(real);
    if (!fits) {
      errno = ENAMETOOLONG;
      return -1;
    }
  }
  snprintf(o->tmp, sizeof o->tmp, "%s.tmp.%ld", o->path, (long)getpid());
  gu_tmp_register(o->tmp);
  o->f = fopen(o->tmp, "wb");
  if (!o->f)
    gu_tmp_unregister(o->tmp);
  return o->f ? 0 : -1;
}

int gu_png_install(const char *tmp, const char *path, char *err, size_t errlen)
{
  size_t n = 0;
  char *png = gu_read_file(tmp, &n);
  remove(tmp);
  static const unsigned char iend[12] = {0, 0, 0, 0, 'I', 'E', 'N', 'D', 0xae, 0x42, 0x60, 0x82};
  if (!png || n < 8 + 12 || memcmp(png, "\x89PNG\r\n\x1a\n", 8) ||
      memcmp(png + n - 12, iend, 12)) {
    free(png);
    /* the library does not report its write errors: a full file system is
       the likely one, said when it is so */
    char dir[1024];
    struct statvfs vs;
    const int full = split_dir(path, dir, sizeof dir) && statvfs(dir, &vs) == 0 &&
                     vs.f_bavail == 0;
    snprintf(err, errlen, "%s: the plotting library wrote no complete PNG (%zu bytes)%s", path,
             n, full ? ": no space left on the file system" : "");
    return -1;
  }
  gu_out o;
  int bad = gu_out_open(&o, path) != 0;
  if (!bad && fwrite(png, 1, n, o.f) != n) {
    gu_out_abort(&o);
    bad = 1;
  } else if (!bad)
    bad = gu_out_commit(&o) != 0;
  free(png);
  if (bad)
    snprintf(err, errlen, "%s: %s", path, strerror(errno));
  return bad ? -1 : 0;
}

int gu_same_path(const char *a, const char *b)
{
  struct stat sa, sb;
  if (stat(a, &sa) == 0 && stat(b, &sb) == 0)
    return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
  char da[1024], db[1024];
  const char *na = split_dir(a, da, sizeof da), *nb = split_dir(b, db, sizeof db);
  if (!na || !nb || strcmp(na, nb))
    return 0;
  char *ra = realpath(da, NULL), *rb = realpath(db, NULL);
  const int same = ra && rb ? !strcmp(ra, rb) : !strcmp(da, db);
  free(ra);
  free(rb);
  return same;
}

int gu_out_check(const char *path)
{
  const int kind = out_kind(path);
  if (kind < 0)
    return -1;
  if (kind == OUT_STREAM) {
    errno = EINVAL;
    return -1;
  }
  struct stat st;
  char dir[1024];
  if (!split_dir(path, dir, sizeof dir))
    return -1;
  if (stat(dir, &st) != 0)
    return -1;
  if (!S_ISDIR(st.st_mode)) {
    errno = ENOTDIR;
    return -1;
  }
  return access(dir, W_OK | X_OK) == 0 ? 0 : -1;
}

int gu_out_finish(gu_out *o)
{
  if (!o->f)
    return -1;
  int bad = ferror(o->f);
  if (fflush(o->f) != 0)
    bad = 1;
  if (!o->tmp[0]) { /* a stream (gu_out_open): nothing to rename */
    if (fclose(o->f) != 0)
      bad = 1;
    o->f = NULL;
    return bad ? -1 : 0;
  }
  if (!bad && fsync(fileno(o->f)) != 0 && errno != EINVAL)
    bad = 1;
  if (fclose(o->f) != 0)
    bad = 1;
  o->f = NULL;
  if (bad) {
    int e = errno;
    remove(o->tmp);
    gu_tmp_unregister(o->tmp);
    errno = e;
    return -1;
  }
  o->finished = 1;
  return 0;
}

int gu_out_install(gu_out *o)
{
  if (!o->finished) /* a stream is in place already; a failed finish is a failure */
    return o->tmp[0] ? -1 : 0;
  o->finished = 0;
  int bad = rename(o->tmp, o->path) != 0;
  if (bad) {
    int e = errno;
    remove(o->tmp);
    errno = e;
  }
  gu_tmp_unregister(o->tmp);
  return bad ? -1 : 0;
}

int gu_out_commit(gu_out *o)
{
  if (gu_out_finish(o))
    return -1;
  return o->tmp[0] ? gu_out_install(o) : 0;
}

void gu_out_abort(gu_out *o)
{
  if (o->f) {
    fclose(o->f);
    o->f = NULL;
  }
  o->finished = 0;
  if (o->tmp[0]) {
    remove(o->tmp);
    gu_tmp_unregister(o->tmp);
  }
}

char *gu_read_file(const char *path, size_t *len)
{
  FILE *f = fopen(path, "rb");
  if (!f)
    return NULL;
  size_t cap = 4096, n = 0;
  char *buf = malloc(cap);
  if (!buf) {
    fclose(f);
    return NULL;
  }
  for (;;) {
    if (n + 1 >= cap) {
      char *nb = realloc(buf, cap * 2);
      if (!nb) {
        free(buf);
        fclose(f);
        return NULL;
      }
      buf = nb;
      cap *= 2;
    }
    size_t got = fread(buf + n, 1, cap - 1 - n, f);
    n += got;
    if (got == 0)
      break;
  }
  int err = ferror(f);
  fclose(f);
  if (err) {
    free(buf);
    return NULL;
  }
  buf[n] = '\0';
  if (len)
    *len = n;
  return buf;
}

double gu_now(void)
{
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int gu_ncpu(void)
{
  const long n = sysconf(_SC_NPROCESSORS_ONLN);
  return n >= 1 ? (n > 1024 ? 1024 : (int)n) : 1;
}

int gu_stderr_is_tty(void) { return isatty(2); }

void gu_csv_field(FILE *f, const char *s, char sep)
{
  if (strpbrk(s, ",\"\r\n")) {
    fputc('"', f);
    for (const char *c = s; *c; c++) {
      if (*c == '"')
        fputc('"', f);
      fputc(*c, f);
    }
    fputc('"', f);
  } else {
    fputs(s, f);
  }
  fputc(sep, f);
}

int gu_remove_regular(const char *path)
{
  struct stat st;
  return lstat(path, &st) == 0 && S_ISREG(st.st_mode) ? unlink(path) : -1;
}

const char *gu_default_dir(const char *rel, const char *builtin, int *used_builtin)
{
  struct stat st;
  *used_builtin = 0;
  if (stat(rel, &st) == 0 && S_ISDIR(st.st_mode))
    return rel;
  if (builtin && *builtin && stat(builtin, &st) == 0 && S_ISDIR(st.st_mode)) {
    *used_builtin = 1;
    return builtin;
  }
  return rel;
}

int gu_is_option(const char *s)
{
  return s && s[0] == '-' && s[1] == '-' &&
         ((s[2] >= 'a' && s[2] <= 'z') || (s[2] >= 'A' && s[2] <= 'Z'));
}

int gu_parse_double(const char *s, double *out)
{
  if (!s || !*s)
    return -1;
  /* decimal only, as the model reader: no hex (0x10), no inf or nan */
  const char *d = s;
  while (*d == ' ' || *d == '\t')
    d++;
  if (!*d || d[strspn(d, "0123456789+-.eE")])
    return -1;
  char *end;
  errno = 0;
  double v = strtod(s, &end);
  if (errno || *end || !isfinite(v))
    return -1;
  *out = v;
  return 0;
}

int gu_parse_int(const char *s, long lo, long hi, long *out)
{
  if (!s || !*s)
    return -1;
  char *end;
  errno = 0;
  long v = strtol(s, &end, 10);
  if (errno || *end || v < lo || v > hi)
    return -1;
  *out = v;
  return 0;
}

static volatile sig_atomic_t g_interrupted;
static struct sigaction g_old[2]; /* SIGINT's and SIGTERM's before gu_interrupt_arm */
static int g_armed;

static char g_note[2560];
static volatile size_t g_note_len;

static void on_interrupt(int sig)
{
  g_interrupted = sig;
  if (g_note_len) { /* async-signal-safe: one write(2) of a prepared text */
    const int saved = errno;
    ssize_t w = write(STDERR_FILENO, g_note, g_note_len);
    (void)w;
    errno = saved;
  }
}

size_t gu_bom_len(const char *s, size_t n)
{
  return n >= 3 && !memcmp(s, "\xEF\xBB\xBF", 3) ? 3 : 0;
}

void gu_interrupt_note(const char *text)
{
  g_note_len = 0;
  if (!text)
    return;
  const size_t full = strlen(text);
  const size_t len = full < sizeof g_note ? full : sizeof g_note - 1;
  memcpy(g_note, text, len);
  if (len < full && len > 0)
    g_note[len - 1] = '\n'; /* cut: still a line of its own */
  g_note[len] = 0;
  g_note_len = len;
}

volatile sig_atomic_t *gu_interrupt_flag(void)
{
  return &g_interrupted;
}

/* SIGINT and SIGTERM to handler h (sa_flags flags, both blocked while it
 * runs), the previous actions into old (when not NULL); a signal ignored
 * when we started (a job started with &) stays ignored. */
static void catch_int_term(void (*h)(int), int flags, struct sigaction old[2])
{
  struct sigaction sa, prev;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = h;
  sa.sa_flags = flags;
  sigemptyset(&sa.sa_mask);
  sigaddset(&sa.sa_mask, SIGINT);
  sigaddset(&sa.sa_mask, SIGTERM);
  const int sigs[2] = {SIGINT, SIGTERM};
  for (int i = 0; i < 2; i++) {
    sigaction(sigs[i], NULL, &prev);
    if (old)
      old[i] = prev;
    if (prev.sa_handler != SIG_IGN)
      sigaction(sigs[i], &sa, NULL);
  }
}

void gu_interrupt_arm(void)
{
  /* the second signal: the default action */
  catch_int_term(on_interrupt, SA_RESETHAND | SA_RESTART, g_old);
  g_armed = 1;
}

void gu_interrupt_disarm(void)
{
  if (!g_armed)
    return;
  sigaction(SIGINT, &g_old[0], NULL);
  sigaction(SIGTERM, &g_old[1], NULL);
  g_armed = 0;
  g_note_len = 0;
}

void gu_json_str(FILE *f, const char *s)
{
  fputc('"', f);
  for (const unsigned char *c = (const unsigned char *)s; *c; c++) {
    switch (*c) {
    case '"': fputs("\\\"", f); break;
    case '\\': fputs("\\\\", f); break;
    case '\n': fputs("\\n", f); break;
    case '\t': fputs("\\t", f); break;
    case '\r': fputs("\\r", f); break;
    default:
      if (*c < 0x20 || *c == 0x7f)
        fprintf(f, "\\u%04x", *c);
      else
        fputc(*c, f);
    }
  }
  fputc('"', f);
}

void gu_json_num(FILE *f, const char *fmt, double x)
{
  if (isfinite(x))
    fprintf(f, fmt, x);
  else
    fputs("null", f);
}

void gu_json_kstr(FILE *f, const char *key, const char *v, const char *sep)
{
  fprintf(f, "\"%s\": ", key);
  gu_json_str(f, v);
  fputs(sep, f);
}

void gu_json_knum(FILE *f, const char *key, const char *fmt, double x, const char *sep)
{
  fprintf(f, "\"%s\": ", key);
  gu_json_num(f, fmt, x);
  fputs(sep, f);
}

static int mkdir_one(const char *path)
{
  if (mkdir(path, 0777) == 0)
    return 0;
  if (errno != EEXIST)
    return -1;
  struct stat st;
  if (stat(path, &st))
    return -1;
  if (!S_ISDIR(st.st_mode)) {
    errno = ENOTDIR;
    return -1;
  }
  return 0;
}

int gu_mkdir(const char *path)
{
  char p[4096];
  const size_t n = strlen(path);
  if (n == 0 || n >= sizeof p) {
    errno = n ? ENAMETOOLONG : ENOENT;
    return -1;
  }
  memcpy(p, path, n + 1);
  /* each parent, then the path itself (as mkdir -p) */
  for (size_t i = 1; i < n; i++)
    if (p[i] == '/' && p[i - 1] != '/') {
      p[i] = 0;
      const int rc = mkdir_one(p);
      p[i] = '/';
      if (rc)
        return -1;
    }
  return mkdir_one(p);
}

int gu_dir_lock(const char *dir)
{
  const int fd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0)
    return -1;
  if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int e = errno;
    close(fd);
    errno = e;
    return -1;
  }
  return fd;
}

/* The pid of a temporary name "<x>.tmp.<pid>" or "<x>.tmp.<pid>.png", or 0. */
static long tmp_pid(const char *name)
{
  const char *t = NULL;
  for (const char *p = strstr(name, ".tmp."); p; p = strstr(p + 1, ".tmp."))
    t = p; /* the last one */
  if (!t || t == name)
    return 0;
  /* only the temporaries of the files this tool writes: a name before
     ".tmp." with one of their extensions (another program's foo.tmp.123 in
     the same directory is left alone) */
  static const char *const ext[] = {".csv", ".json", ".png", ".png.plot", ".html", ".txt",
                                    ".mot", ".yaml", ".ckpt", ".log", ".c", ".h"};
  int known = 0;
  for (size_t k = 0; k < sizeof ext / sizeof ext[0] && !known; k++) {
    const size_t n = strlen(ext[k]);
    known = (size_t)(t - name) > n && !strncmp(t - n, ext[k], n);
  }
  if (!known)
    return 0;
  const char *d = t + 5, *e = d;
  long pid = 0;
  while (*e >= '0' && *e <= '9' && pid < 100000000L)
    pid = pid * 10 + (*e++ - '0');
  if (e == d || (*e && strcmp(e, ".png")))
    return 0;
  return pid;
}

static int clean_stale(const char *dir, int depth)
{
  DIR *dp = opendir(dir);
  if (!dp)
    return 0;
  int n = 0;
  const long self = (long)getpid();
  for (struct dirent *de; (de = readdir(dp));) {
    if (de->d_name[0] == '.' && (!de->d_name[1] || (de->d_name[1] == '.' && !de->d_name[2])))
      continue;
    char path[2048];
    if (snprintf(path, sizeof path, "%s/%s", dir, de->d_name) >= (int)sizeof path)
      continue;
    struct stat st;
    if (lstat(path, &st) != 0)
      continue;
    if (S_ISDIR(st.st_mode)) {
      if (depth > 0)
        n += clean_stale(path, depth - 1);
      continue;
    }
    const long pid = S_ISREG(st.st_mode) ? tmp_pid(de->d_name) : 0;
    if (pid > 0 && pid != self && kill((pid_t)pid, 0) != 0 && errno == ESRCH &&
        unlink(path) == 0)
      n++;
  }
  closedir(dp);
  return n;
}

int gu_clean_stale_tmp(const char *dir)
{
  return clean_stale(dir, 1);
}

static char g_cleanup_note[512];
static size_t g_cleanup_len;
static int g_cleanup_fd = -1; /* stderr as it was when armed (a plot may silence fd 2) */

static void on_cleanup(int sig)
{
  for (int i = 0; i < GU_MAXTMP; i++)
    if (g_tmp_on[i])
      unlink(g_tmp[i]); /* async-signal-safe, as write, signal and raise */
  if (g_cleanup_len) {
    ssize_t w = write(g_cleanup_fd >= 0 ? g_cleanup_fd : STDERR_FILENO, g_cleanup_note,
                      g_cleanup_len);
    (void)w;
  }
  signal(sig, SIG_DFL);
  raise(sig);
}

void gu_cleanup_arm(const char *note)
{
  g_cleanup_len = 0;
  if (g_cleanup_fd < 0)
    g_cleanup_fd = fcntl(STDERR_FILENO, F_DUPFD_CLOEXEC, 3);
  if (note) {
    snprintf(g_cleanup_note, sizeof g_cleanup_note, "%s", note);
    g_cleanup_len = strlen(g_cleanup_note);
  }
  catch_int_term(on_cleanup, 0, NULL); /* one run of the handler, not one per signal */
}
