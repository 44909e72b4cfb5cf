/* gen_driver.c — the generator's pipeline: passes in order, checker between
 * them, optional graph dump, command-line front end. */
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "gen_cfile.h"
#include "gen_driver.h"
#include "gen_expr.h"
#include "gen_mech.h"
#include "gm_model.h"
#include "gu_util.h"

typedef struct state {
  const gen_driver_opts *o;
  gm_model *m;
  gen_graph *g;
  gen_mech s;
  int derived;
  char name[GM_NAME_MAX + 8];
  const char *model_base;
} state;

typedef int (*pass_fn)(state *st, char *err, size_t errlen);

static int p_parse(state *st, char *err, size_t errlen)
{
  return gm_model_load(st->o->model, st->m, err, errlen) == 0 ? 0 : 2;
}

static int p_derive(state *st, char *err, size_t errlen)
{
  st->g = gen_graph_new(0);
  if (gen_mech_derive(&st->s, st->g, st->m, err, errlen) != 0)
    return 2;
  st->derived = 1;
  return 0;
}

static int p_diff(state *st, char *err, size_t errlen)
{
  return gen_mech_differentiate(&st->s, err, errlen) == 0 ? 0 : 1;
}

static int p_bake(state *st, char *err, size_t errlen)
{
  if (!st->o->bake)
    return 0;
  return gen_mech_bake(&st->s, err, errlen) == 0 ? 0 : 1;
}

static int p_factor(state *st, char *err, size_t errlen)
{
  return gen_mech_factor(&st->s, err, errlen) == 0 ? 0 : 1;
}

static int p_hoist(state *st, char *err, size_t errlen)
{
  return gen_mech_hoist(&st->s, err, errlen) == 0 ? 0 : 1;
}

static int p_emit(state *st, char *err, size_t errlen)
{
  if (!st->o->out_dir)
    return 0;
  gen_cfile_opts co = {st->o->out_dir, st->name, st->model_base};
  const int w = gen_cfile_write(&st->s, &co, err, errlen);
  return w == 0 ? 0 : w == -2 ? 2 : 1; /* 2: -o cannot be a directory */
}

static const struct {
  const char *name;
  pass_fn run;
  const char *doc;
} passes[] = {
  {"parse", p_parse, "read and validate the model file"},
  {"derive", p_derive, "kinematics, M, bias, Q, residual, contact Jacobians, energies, welds"},
  {"differentiate", p_diff, "d(contact velocity)/dq, dR/dq, dR/dqd"},
  {"bake", p_bake, "parameters -> the model's numbers (only with --bake)"},
  {"factor", p_factor, "forward dynamics: sparse symbolic U D U^T of M"},
  {"hoist", p_hoist, "parameter-only subexpressions -> derived parameters (not baked)"},
  {"emit", p_emit, "schedule and write <name>.h and <name>.c"},
};
#define NPASS ((int)(sizeof passes / sizeof passes[0]))

const char *const gen_driver_passes[] = {"parse", "derive", "differentiate", "bake",
                                         "factor", "hoist", "emit", NULL};

static void dump_layout(const state *st, FILE *f)
{
  gen_layout *L = malloc(sizeof *L);
  char err[512];
  if (!L || gen_layout_build(st->m, L, err, sizeof err) != 0) {
    fprintf(f, "; layout: %s\n", L ? err : "out of memory");
    free(L);
    return;
  }
  fprintf(f, "; model %s: %d coordinates, %d bodies (%d model bodies), %d contacts, "
             "%d reaction welds, %d parameters\n",
          st->m->name, L->nq, L->nbody, st->m->nbody, st->m->ncontact, L->nweld, L->np);
  for (int i = 0; i < L->nq + L->nvirt; i++)
    fprintf(f, "q[%d] %s%s\n", i, L->q_names[i], i >= L->nq ? " (virtual, held)" : "");
  for (int d = 0; d < L->nbody; d++) {
    fprintf(f, "body[%d] %s:", d, st->m->bodies[L->body_frame[d]].name);
    for (int k = 0; k < st->m->nbody; k++)
      if (L->frame_body[k] == d)
        fprintf(f, " %s", st->m->bodies[k].name);
    fputc('\n', f);
  }
  for (int i = 0; i < L->np; i++)
    fprintf(f, "p[%d] %s\n", i, L->p_names[i]);
  fprintf(f, "; structure hash %016llx\n", (unsigned long long)gen_layout_hash(st->m, L));
  free(L);
}

int gen_driver_run(const gen_driver_opts *o)
{
  const char *prog = o->prog ? o->prog : "gaitgen";
  int check = o->check;
#ifndef NDEBUG
  check = 1;
#endif
  state st;
  memset(&st, 0, sizeof st);
  st.o = o;
  st.m = calloc(1, sizeof *st.m);
  if (!st.m) {
    fprintf(stderr, "%s: out of memory\n", prog);
    return 1;
  }
  const char *slash = strrchr(o->model, '/');
  st.model_base = slash ? slash + 1 : o->model;
  char err[1024] = "";
  int rc = 0;
  for (int k = 0; k < NPASS && rc == 0; k++) {
    double t0 = gu_now();
    rc = passes[k].run(&st, err, sizeof err);
    if (rc != 0) {
      if (k == 0)
        fprintf(stderr, "%s\n", err); /* the reader's FILE:LINE: FIELD: message */
      else
        fprintf(stderr, "%s: %s\n", prog, err);
      break;
    }
    if (k == 0) {
      /* The name is known once the model is read. */
      if (o->name)
        snprintf(st.name, sizeof st.name, "%s", o->name);
      else
        snprintf(st.name, sizeof st.name, "%s%s", st.m->name, o->bake ? "_baked" : "");
      if (!gen_cfile_name_ok(st.name)) {
        if (o->name)
          fprintf(stderr, "%s: --name '%s' cannot name the generated code: %s\n", prog,
                  st.name, gen_cfile_name_why(st.name));
        else /* the model file's name: */
          fprintf(stderr, "%s: %s:%d: name: '%s' cannot name the generated code: %s (use "
                  "--name)\n", prog, o->model, st.m->name_line, st.name,
                  gen_cfile_name_why(st.name));
        rc = 2;
        break;
      }
      /* a fixed root and nothing but welds: nothing moves */
      int moving = 0;
      for (int b = 0; b < st.m->nbody; b++)
        moving |= st.m->bodies[b].joint != GM_JOINT_FIXED &&
                  st.m->bodies[b].joint != GM_JOINT_WELD;
      if (!moving) {
        fprintf(stderr, "%s: %s:%d: bodies: the model has no coordinates (a fixed root and "
                "only welds): there are no equations of motion to generate\n", prog,
                st.m->path, st.m->bodies[0].line);
        rc = 2;
        break;
      }
    }
    if (o->verbose)
      fprintf(stderr, "%s: %-13s %8.3f ms  %u nodes\n", prog, passes[k].name,
              1e3 * (gu_now() - t0), st.g ? (unsigned)gen_graph_size(st.g) : 0u);
    if (check && st.g && gen_graph_check(st.g, err, sizeof err) != 0) {
      fprintf(stderr, "%s: graph check failed after pass %s: %s\n", prog, passes[k].name, err);
      rc = 1;
      break;
    }
    if (o->dump_after && !strcmp(o->dump_after, passes[k].name)) {
      if (!st.g) {
        dump_layout(&st, stdout);
      } else {
        int nr = 0;
        gen_id *roots = gen_mech_all_roots(&st.s, &nr);
        printf("; after pass %s: outputs", passes[k].name);
        for (int j = 0; j < GEN_NOUT; j++)
          if (st.s.len[j])
            printf(" %s[%d]", gen_output_names[j], st.s.len[j]);
        printf("\n");
        gen_graph_dump(st.g, roots, nr, stdout);
        free(roots);
      }
      fflush(stdout);
      if (!o->out_dir)
        break;
    }
  }
  if (st.g) {
    gen_mech_free(&st.s);
    gen_graph_free(st.g);
  }
  free(st.m);
  return rc;
}

void gen_driver_usage(FILE *f, const char *prog)
{
  fprintf(f,
          "usage: %s MODEL.yaml -o DIR [--bake] [--name NAME] [--dump-after PASS]\n"
          "       [--check] [-v]\n\n"
          "Derive the closed-form equations of motion of a planar walker model and\n"
          "write DIR/<name>.h and DIR/<name>.c (see docs/generator.md).\n\n"
          "options:\n"
          "  -o, --output DIR     directory for the generated files, created if missing\n"
          "                       (may be left out with --dump-after: then nothing is\n"
          "                       written)\n"
          "  --bake               fold the model's numbers in as constants (faster code\n"
          "                       that ignores p; default name <model>_baked)\n"
          "  --name NAME          C prefix and file name (default: the model's name)\n"
          "  --dump-after PASS    print the expression graph after PASS to stdout\n"
          "                       (after parse: coordinates, bodies, parameters)\n"
          "  --check              run the graph invariant checker after every pass\n"
          "                       (always on in debug builds)\n"
          "  -v, --verbose        pass timings and graph sizes on stderr\n"
          "  -h, --help           this text\n\n"
          "passes, in order:\n",
          prog);
  for (int k = 0; k < NPASS; k++)
    fprintf(f, "  %-14s %s\n", passes[k].name, passes[k].doc);
  fprintf(f, "\nexit status: 0 written, 2 bad usage or bad model, 1 other failure\n");
}

/* "--opt=value" or "--opt value". */
static const char opt_missing[] = ""; /* an option given last, without its value */

static const char *opt_value(int argc, char **argv, int *i, const char *opt)
{
  size_t n = strlen(opt);
  if (strncmp(argv[*i], opt, n) != 0)
    return NULL;
  if (argv[*i][n] == '=')
    return argv[*i] + n + 1;
  if (argv[*i][n] != '\0')
    return NULL;
  if (*i + 1 >= argc || gu_is_option(argv[*i + 1]))
    return opt_missing;
  return argv[++*i];
}

int gen_driver_main(int argc, char **argv, const char *prog)
{
  gen_driver_opts o = {0};
  o.prog = prog;
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i], *v;
    if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
      gen_driver_usage(stdout, prog);
      return 0;
    } else if (!strcmp(a, "--bake")) {
      o.bake = 1;
    } else if (!strcmp(a, "--check")) {
      o.check = 1;
    } else if (!strcmp(a, "-v") || !strcmp(a, "--verbose")) {
      o.verbose = 1;
    } else if ((v = opt_value(argc, argv, &i, "-o")) || (v = opt_value(argc, argv, &i, "--output"))) {
      if (!*v) {
        fprintf(stderr, "%s: -o needs a directory\n", prog);
        return 2;
      }
      o.out_dir = v;
    } else if ((v = opt_value(argc, argv, &i, "--name"))) {
      if (v == opt_missing) {
        fprintf(stderr, "%s: --name needs a value (see --help)\n", prog);
        return 2;
      }
      if (!gen_cfile_name_ok(v)) {
        fprintf(stderr, "%s: --name '%s': %s\n", prog, v, gen_cfile_name_why(v));
        return 2;
      }
      o.name = v;
    } else if ((v = opt_value(argc, argv, &i, "--dump-after"))) {
      if (v == opt_missing) {
        fprintf(stderr, "%s: --dump-after needs a pass (see --help)\n", prog);
        return 2;
      }
      if (o.dump_after) { /* one dump: the last one named would win */
        fprintf(stderr, "%s: --dump-after given twice ('%s' and '%s'): one pass\n", prog,
                o.dump_after, v);
        return 2;
      }
      int ok = 0;
      for (int k = 0; gen_driver_passes[k]; k++)
        ok |= !strcmp(v, gen_driver_passes[k]);
      if (!ok) {
        fprintf(stderr, "%s: --dump-after '%s': no such pass (", prog, v);
        for (int k = 0; gen_driver_passes[k]; k++)
          fprintf(stderr, "%s%s", k ? ", " : "", gen_driver_passes[k]);
        fprintf(stderr, ")\n");
        return 2;
      }
      o.dump_after = v;
    } else if (a[0] == '-' && a[1] != '\0') {
      fprintf(stderr, "%s: unknown option '%s' (see --help)\n", prog, a);
      return 2;
    } else if (o.model) {
      fprintf(stderr, "%s: one model file only ('%s' and '%s')\n", prog, o.model, a);
      return 2;
    } else {
      o.model = a;
    }
  }
  if (!o.model) {
    fprintf(stderr, "%s: no model file given (see --help)\n", prog);
    return 2;
  }
  if (!o.out_dir && !o.dump_after) {
    fprintf(stderr, "%s: -o DIR is required (see --help)\n", prog);
    return 2;
  }
  /* a pass that does not run in this generation has no graph after it */
  if (o.dump_after && ((!strcmp(o.dump_after, "bake") && !o.bake) ||
                       (!strcmp(o.dump_after, "hoist") && o.bake))) {
    fprintf(stderr, "%s: --dump-after %s: that pass runs only %s\n", prog, o.dump_after,
            o.bake ? "without --bake (baked code has no parameters to hoist)" : "with --bake");
    return 2;
  }
  struct stat ost;
  if (o.out_dir && stat(o.out_dir, &ost) == 0 && !S_ISDIR(ost.st_mode)) { /* bad usage */
    fprintf(stderr, "%s: -o %s: Not a directory\n", prog, o.out_dir);
    return 2;
  }
  return gen_driver_run(&o);
}
