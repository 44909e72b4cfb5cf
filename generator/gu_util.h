/* gu_util.h — small helpers shared by every part of the toolchain.
 * Lowest layer: depends on libc only. */
#ifndef GU_UTIL_H
#define GU_UTIL_H

#include <signal.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

/* FNV-1a 64-bit hash of a byte buffer; chain with the previous value. */
#define GU_FNV_INIT 0xcbf29ce484222325ull
uint64_t gu_fnv1a(uint64_t h, const void *data, size_t len);

/* Whole-or-nothing output files: gu_out_open writes into "<path>.tmp.<pid>",
 * gu_out_commit flushes, fsyncs and renames it over <path>; gu_out_abort
 * removes the temporary.  A reader never sees a half-written file.  A path
 * that is a symbolic link replaces the file it names; one that is a
 * terminal, pipe or device (/dev/stdout) is written in place, as a stream;
 * a directory is refused (EISDIR). */
typedef struct gu_out {
  FILE *f;
  char path[1024];
  char tmp[1100];
  int finished; /* gu_out_finish done, gu_out_install not yet */
} gu_out;
int gu_out_open(gu_out *o, const char *path);   /* 0 or -1 (errno set) */
int gu_out_commit(gu_out *o);                   /* 0 or -1; temp removed on error */
void gu_out_abort(gu_out *o);
/* gu_out_commit in two steps, for files that must appear together (a header
 * and its source): finish = flush, fsync and close the temporary (removed on
 * error); install = rename it into place.  Finish every file of the set
 * first, then install them, so that a write error leaves none replaced. */
int gu_out_finish(gu_out *o);                   /* 0 or -1 (errno set) */
int gu_out_install(gu_out *o);                  /* 0 or -1 (errno set) */

/* A PNG file a library wrote at tmp, checked whole (the signature, and the
 * IEND chunk last: a full disk cuts a file short) and put at path as gu_out
 * puts a file; tmp is removed either way.  0, or -1 with the reason in err
 * (naming path). */
int gu_png_install(const char *tmp, const char *path, char *err, size_t errlen);

/* 1 when paths a and b name the same file: the same inode when both exist,
 * else the same name in the same real directory (a file about to be
 * written); 0 otherwise. */
int gu_same_path(const char *a, const char *b);

/* Whether path can be written as a file (by gu_out or fopen "w"): 0 when it
 * is a regular file or does not exist and its directory does and is
 * writable; -1 with errno set otherwise (EISDIR, EINVAL for another kind of
 * file, or the directory's error: ENOENT, ENOTDIR, EACCES). */
int gu_out_check(const char *path);

/* Make the directory path and its missing parents (as mkdir -p); a part
 * that exists must be a directory: 0, or -1 with errno set (ENOTDIR when a
 * part is something else). */
int gu_mkdir(const char *path);

/* Hold an exclusive lock on the directory dir (flock on the directory
 * itself, no lock file) for as long as the returned descriptor stays open
 * (the process's end releases it).  Returns the descriptor, or -1 with errno
 * (EWOULDBLOCK: another process holds it). */
int gu_dir_lock(const char *dir);

/* Read a whole file into a NUL-terminated malloc'd buffer (caller frees). */
char *gu_read_file(const char *path, size_t *len);
/* The length of a UTF-8 byte-order mark at the start of s (n bytes): 3 or 0
 * (spreadsheets save CSV with one; libyaml reads past it uncounted). */
size_t gu_bom_len(const char *s, size_t n);

/* Monotonic wall clock in seconds. */
double gu_now(void);

/* Processors online (at least 1). */
int gu_ncpu(void);

/* 1 when stderr is a terminal (progress lines are shown only then). */
int gu_stderr_is_tty(void);

/* Graceful interruption of long work (gait optimise, gait study): after
 * gu_interrupt_arm, the first SIGINT or SIGTERM sets the flag to the signal's
 * number (the work stops at its next safe point, e.g. between polls, and says
 * how to resume); a second one acts as it would without the handler.  The
 * flag stays set (a later arm does not clear it).  gu_interrupt_disarm
 * restores the previous handlers. */
volatile sig_atomic_t *gu_interrupt_flag(void);
void gu_interrupt_arm(void);
void gu_interrupt_disarm(void);
/* A text the handler writes to stderr when the first signal arrives (NULL:
 * none; disarm clears it): what happens next, said at once, before a launcher
 * such as mpirun follows its SIGTERM with SIGKILL. */
void gu_interrupt_note(const char *text);

/* Remove the temporary files a run killed outright (SIGKILL, a crash) left in
 * dir and in its subdirectories one level down: names ending ".tmp.<pid>" (gu_out's,
 * and the plots' ".plot.tmp.<pid>") or ".tmp.<pid>.png" (the plots' names
 * before) whose process no longer exists, and whose name before ".tmp." has
 * the extension of a file this tool writes (.csv .json .png .html .txt .mot
 * .yaml .ckpt .log .c .h): another program's temporaries are left alone.  For a
 * directory the caller holds the lock of (gu_dir_lock).  Returns how many. */
int gu_clean_stale_tmp(const char *dir);

/* Temporary files being written, which a SIGINT or SIGTERM caught by
 * gu_cleanup_arm's handler removes (gu_out registers its own; the plots
 * register the files PLplot writes). */
void gu_tmp_register(const char *path);
void gu_tmp_unregister(const char *path);
/* From now on SIGINT and SIGTERM remove the registered temporary files,
 * write note (when not NULL) to stderr and end the process by the signal
 * (exit status 128 + its number).  gu_interrupt_arm takes the signals over
 * while it is armed and gives them back to this handler when disarmed. */
void gu_cleanup_arm(const char *note);

/* Parse a finite double / positive integer option value; 0 on success. */
int gu_parse_double(const char *s, double *out);

/* 1 when a command-line word is an option ("--" and a letter), so that it is
 * not taken as the value of the option before it ("--checkpoint --out DIR":
 * --checkpoint has no value); a negative number ("-1") is a value. */
int gu_is_option(const char *s);
int gu_parse_int(const char *s, long lo, long hi, long *out);

/* One CSV field as RFC 4180 asks: quoted, its quotes doubled, when it holds a
 * comma, a quote or a line break; then sep (',' or '\n'). */
void gu_csv_field(FILE *f, const char *s, char sep);

/* Remove path when it is a regular file (an earlier run's output this run
 * replaces or failed to write); a link, directory or device is left alone.
 * 0 when removed. */
int gu_remove_regular(const char *path);

/* A default directory given relative to the current one (`models`, `data`):
 * rel when it is a directory here, else builtin (the source tree's, compiled
 * in) when that is one, else rel (whose absence the caller reports).  *used_builtin
 * says which, so the caller can say where the files came from. */
const char *gu_default_dir(const char *rel, const char *builtin, int *used_builtin);

/* JSON output.  gu_json_str writes s as a JSON string literal: quote,
 * backslash and control characters (< 0x20, 0x7f) escaped, every other byte
 * as it is (a UTF-8 path stays readable).  gu_json_num writes x with the
 * printf format fmt (one double conversion), or null when x is not finite
 * (JSON has no NaN or infinity). */
void gu_json_str(FILE *f, const char *s);
void gu_json_num(FILE *f, const char *fmt, double x);
/* "key": value, then sep (key: a plain identifier, written as it is). */
void gu_json_kstr(FILE *f, const char *key, const char *v, const char *sep);
void gu_json_knum(FILE *f, const char *key, const char *fmt, double x, const char *sep);

#endif
