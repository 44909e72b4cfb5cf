/* test_sim_cli_muscles.c — `gait simulate` distributes the joint torques over
 * the muscles: samples.csv carries per-muscle forces and stresses, the summary
 * carries the fatigue and Phi, and Phi = fatigue / distance (Eq. 5.11) with
 * the distance the same summary reports.  Every summary.json is JSON
 * (tests/test_json.h), also for a run too short for a stance fraction, whose
 * non-finite values are null; --out makes missing parents.  Also: a bad
 * --muscle-solver value, --rtol 2, --out onto a regular file (refused before the run)
 * and a run longer than the samples a run keeps are usage errors. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

#include "gu_util.h"

#include "test_check.h"
#include "test_json.h"

static double json_num(const char *s, const char *key)
{
  char k[128];
  snprintf(k, sizeof k, "\"%s\": ", key);
  const char *p = strstr(s, k);
  return p ? strtod(p + strlen(k), NULL) : NAN;
}

/* DIR/NAME's text (NULL when unreadable). */
static char *read_in(const char *dir, const char *name)
{
  char path[1200];
  snprintf(path, sizeof path, "%s/%s", dir, name);
  return gu_read_file(path, NULL);
}

/* CMD (output into DIR/NAME) is refused before its run: exit 2, no verdict
 * printed, and a message holding every one of the texts after NAME (a
 * NULL-terminated list). */
static void refused(const char *cmd, const char *dir, const char *name, ...)
{
  char full[4096];
  snprintf(full, sizeof full, "%s > %s/%s 2>&1", cmd, dir, name);
  const int rc = system(full);
  char *msg = read_in(dir, name);
  CHECK(rc != -1 && WEXITSTATUS(rc) == 2 && msg && !strstr(msg, "verdict"),
        "%s: exit %d, '%s' (a refusal before the run expected)", cmd, WEXITSTATUS(rc),
        msg ? msg : "");
  va_list ap;
  va_start(ap, name);
  for (const char *want; (want = va_arg(ap, const char *));)
    CHECK(msg && strstr(msg, want), "%s: '%s' ('%s' expected)", cmd, msg ? msg : "", want);
  va_end(ap);
  free(msg);
}

int main(int argc, char **argv)
{
  if (argc < 3)
    return 2;
  const char *gait = argv[1], *root = argv[2];
  char dir[] = "/tmp/gait-sim-mus-XXXXXX";
  if (!mkdtemp(dir))
    return 2;
  char cmd[2048];
  double fat_exact = NAN;
  for (int solver = 0; solver < 2; solver++) {
    /* each solver's run into a directory of its own, so that a run that
       wrote nothing cannot be read from the other's files */
    const char *sname = solver ? "ipopt" : "exact";
    char sdir[1200];
    snprintf(sdir, sizeof sdir, "%s/%s", dir, sname);
    snprintf(cmd, sizeof cmd,
             "%s simulate --model %s/models/normal.yaml --time 1 --quiet --muscle-solver %s "
             "--out %s > %s/stdout.txt 2>&1",
             gait, root, sname, sdir, dir);
    int rc = system(cmd);
    /* 1 s holds no complete stride: the run is done and its verdict fails
       (exit 1) */
    CHECK(rc != -1 && WEXITSTATUS(rc) == 1, "simulate exit %d", WEXITSTATUS(rc));
    char path[1300];
    snprintf(path, sizeof path, "%s/summary.json", sdir);
    char *sum = gu_read_file(path, NULL);
    CHECK(sum != NULL, "no summary.json");
    if (!sum)
      break;
    CHECK(tj_valid(sum), "summary.json is not JSON");
    char want[64];
    snprintf(want, sizeof want, "\"solver\": \"%s\"", sname);
    CHECK(strstr(sum, want) != NULL, "summary.json does not say %s", want);
    const double fat = json_num(sum, "fatigue"), phi = json_num(sum, "phi");
    const double dist = json_num(sum, "distance_m");
    CHECK(isfinite(fat) && fat > 0, "fatigue %g", fat);
    /* Ipopt (the run as batched NLPs) against the exact dual Newton solver */
    if (solver == 0)
      fat_exact = fat;
    else
      CHECK(fabs(fat - fat_exact) <= 1e-7 * fat_exact, "fatigue ipopt %.9g vs exact %.9g", fat,
            fat_exact);
    CHECK(dist > 0 && fabs(phi - fat / dist) <= 1e-6 * phi, "phi %.9g vs fatigue/distance %.9g",
          phi, fat / dist);
    CHECK(json_num(sum, "failed_leg_samples") == 0, "muscle failures");
    CHECK(strstr(sum, "\"r_soleus\"") && strstr(sum, "\"l_gluteus\""), "per-muscle entries");
    free(sum);
    snprintf(path, sizeof path, "%s/samples.csv", sdir);
    char *csv = gu_read_file(path, NULL);
    CHECK(csv && strstr(csv, ",F_r_soleus_N,") && strstr(csv, ",sigma_l_vasti_MPa,") &&
              strstr(csv, ",fatigue_rate_r_MPa,fatigue_rate_l_MPa"),
          "muscle columns in samples.csv");
    /* 1 s at 100 Hz: 101 rows and a header */
    int rows = 0;
    for (const char *p = csv; p && *p; p++)
      rows += *p == '\n';
    CHECK(rows == 102, "%d lines in samples.csv", rows);
    free(csv);
  }
  /* 0.5 s has no full stride: no stance fraction or clock rate (not finite),
     and the summary is still JSON, with null for them */
  snprintf(cmd, sizeof cmd,
           "%s simulate --model %s/models/normal.yaml --time 0.5 --quiet --out %s/new/nested > "
           "/dev/null 2>&1",
           gait, root, dir);
  int rc0 = system(cmd);
  CHECK(rc0 != -1 && WEXITSTATUS(rc0) == 1, "0.5 s simulate exit %d (does not walk: 1)",
        WEXITSTATUS(rc0));
  {
    char path[1200];
    /* --out with missing parents: made, as mkdir -p */
    snprintf(path, sizeof path, "%s/new/nested/summary.json", dir);
    char *sum = gu_read_file(path, NULL);
    CHECK(sum && tj_valid(sum), "0.5 s summary.json is not JSON");
    CHECK(sum && strstr(sum, "\"stance_fraction\": {\"right\": null, \"left\": null}"),
          "0.5 s summary: stance fractions not null");
    char st[64] = "";
    CHECK(sum && tj_string(sum, "status", st, sizeof st) == 0 && !strcmp(st, "completed"),
          "0.5 s summary: status '%s'", st);
    free(sum);
  }
  snprintf(cmd, sizeof cmd,
           "%s simulate --model %s/models/normal.yaml --muscle-solver fast > /dev/null 2>&1", gait,
           root);
  int rc = system(cmd);
  CHECK(WEXITSTATUS(rc) == 2, "bad --muscle-solver exit %d", WEXITSTATUS(rc));
  /* a hip gain typed 10^9 times too large (6.0e12 N m/rad): the run stops as
     a stepper failure after its step budget (rt_sim_opts.max_step_rate), in
     seconds; it ran for hours, 10^-7 s steps */
  snprintf(cmd, sizeof cmd,
           "sed 's/hip:   {kp: 6000.0,/hip:   {kp: 6.0e12,/' %s/models/normal.yaml > %s/kp.yaml "
           "&& %s simulate --model %s/kp.yaml --time 3 --settle 0 --no-muscles --out %s/kp > "
           "%s/kp.txt 2>&1", root, dir, gait, dir, dir, dir);
  rc = system(cmd);
  CHECK(WEXITSTATUS(rc) == 1, "a 6e12 hip gain: exit %d (1: does not walk)", WEXITSTATUS(rc));
  {
    char *msg = read_in(dir, "kp/summary.json");
    CHECK(msg && strstr(msg, "too much work") && strstr(msg, "\"stepper failure\""),
          "a 6e12 hip gain: summary %s", msg ? msg : "(none)");
    const double steps = json_num(msg, "steps");
    CHECK(steps > 0 && steps <= 2.0e5 * (3.0 + 1.0), "a 6e12 hip gain: %g steps", steps);
    free(msg);
  }
  /* a walker without foot contacts: refused (it was run, and fell through the
     floor at t = 0); a --time the output rate does not divide: refused (the
     distance stopped at the last sample and was divided by the whole time) */
  snprintf(cmd, sizeof cmd,
           "awk '/^  contacts:/{skip=1;next} skip && /^(  )?[a-z_]+:/{skip=0} !skip' "
           "%s/models/normal.yaml > %s/nocontacts.yaml && %s simulate --model %s/nocontacts.yaml "
           "--time 1", root, dir, gait, dir);
  refused(cmd, dir, "nocontacts.txt", "needs foot contact points", (const char *)NULL);
  /* a contact law too soft to stand on (k 1e-3: the start's feet 330 m deep,
     reported as a fall at the trunk's -329 m): refused with the sink */
  snprintf(cmd, sizeof cmd,
           "sed 's/^  k: [0-9.e+-]* /  k: 1.0e-3 /' %s/models/normal.yaml > %s/soft.yaml && "
           "grep -q '^  k: 1.0e-3 ' %s/soft.yaml && %s simulate --model %s/soft.yaml --time 1",
           root, dir, dir, gait, dir);
  refused(cmd, dir, "soft.txt", "contact_law: k 0.001", "the floor cannot carry the walker",
          (const char *)NULL);
  snprintf(cmd, sizeof cmd, "%s simulate --model %s/models/normal.yaml --time 1.005 --quiet",
           gait, root);
  refused(cmd, dir, "offgrid.txt", "the output rate must divide the time", (const char *)NULL);
  /* a mistyped switch is unknown (it was "needs a value"), and an option
     after a value option is not its value */
  snprintf(cmd, sizeof cmd, "%s simulate --model %s/models/normal.yaml --no-muscle", gait, root);
  refused(cmd, dir, "typo.txt", "unknown option '--no-muscle'", (const char *)NULL);
  snprintf(cmd, sizeof cmd, "%s simulate --model %s/models/normal.yaml --out --quiet", gait, root);
  refused(cmd, dir, "noval.txt", "--out needs a value", (const char *)NULL);
  /* options the run would not use: refused, not ignored */
  snprintf(cmd, sizeof cmd, "%s simulate --model %s/models/normal.yaml --settle 0 "
           "--settle-phase 0.6", gait, root);
  refused(cmd, dir, "unused1.txt", "this run does not settle (--settle 0)", (const char *)NULL);
  snprintf(cmd, sizeof cmd, "%s simulate --model %s/models/normal.yaml --no-muscles "
           "--muscle-solver ipopt", gait, root);
  refused(cmd, dir, "unused2.txt", "which --no-muscles skips", (const char *)NULL);
  /* --rtol as the model file's simulation.rtol: 0 < rtol < 1 (2 used to run, and fall) */
  snprintf(cmd, sizeof cmd, "%s simulate --model %s/models/normal.yaml --rtol 2 > /dev/null 2>&1",
           gait, root);
  rc = system(cmd);
  CHECK(WEXITSTATUS(rc) == 2, "--rtol 2: exit %d", WEXITSTATUS(rc));
  /* --out onto a regular file: refused before the run (no verdict printed) */
  snprintf(cmd, sizeof cmd,
           "%s simulate --model %s/models/normal.yaml --out %s/stdout.txt > %s/onfile.txt 2>&1",
           gait, root, dir, dir);
  rc = system(cmd);
  CHECK(WEXITSTATUS(rc) == 2, "--out onto a file: exit %d", WEXITSTATUS(rc));
  {
    char *msg = read_in(dir, "onfile.txt");
    CHECK(msg && strstr(msg, "--out") && strstr(msg, "Not a directory") && !strstr(msg, "verdict"),
          "--out onto a file: %s", msg ? msg : "(no message)");
    free(msg);
  }
  /* a leg joint the walking controller does not know by name (the knee
     renamed knee_joint everywhere): refused, naming the trajectory's line,
     not run with the knee undriven */
  snprintf(cmd, sizeof cmd,
           "sed -E 's/\\bknee\\b/knee_joint/g' %s/models/normal.yaml > %s/renamed.yaml && "
           "%s simulate --model %s/renamed.yaml --time 1 --quiet", root, dir, gait, dir);
  refused(cmd, dir, "renamed.txt", "renamed.yaml:", "trajectories.joints.knee_joint",
          "would be ignored", (const char *)NULL);
  /* a muscle outside legs.muscles: refused with its line (the runtime shares
     each leg's torques among that leg's muscles; it used to be ignored, its
     force NaN in every row); a model without muscles: said, not Phi = 0 */
  snprintf(cmd, sizeof cmd,
           "(cat %s/models/normal.yaml; printf 'muscles:\\n  - name: psoas_pair\\n"
           "    pcsa_cm2: 50.0\\n    arms_cm: {r_hip: 3.0, l_hip: 3.0}\\n') > %s/top.yaml && "
           "%s simulate --model %s/top.yaml --time 1 --quiet", root, dir, gait, dir);
  refused(cmd, dir, "top.txt", "top.yaml:", "'psoas_pair' is not a leg muscle",
          (const char *)NULL);
  snprintf(cmd, sizeof cmd,
           "awk '/^  muscles:/{skip=1;next} skip && /^(  )?[a-z_]+:/{skip=0} !skip' "
           "%s/models/normal.yaml > %s/none.yaml && %s simulate --model %s/none.yaml --time 1 "
           "--out %s/none > %s/none.txt 2>&1",
           root, dir, gait, dir, dir, dir);
  rc = system(cmd);
  CHECK(WEXITSTATUS(rc) <= 1, "a model without muscles: exit %d", WEXITSTATUS(rc));
  {
    char *msg = read_in(dir, "none.txt");
    CHECK(msg && strstr(msg, "muscles: the model has none") && !strstr(msg, "Phi ="),
          "a model without muscles: %s", msg ? msg : "(no message)");
    free(msg);
  }
  /* an --out name too long for its files' names: refused (its files were
     written under cut names, samp, even, summ, with exit 0) */
  {
    char longdir[1100];
    int n = snprintf(longdir, sizeof longdir, "%s/", dir);
    for (; n < 1040; n++)
      longdir[n] = (n % 200) ? 'd' : '/';
    longdir[n] = 0;
    snprintf(cmd, sizeof cmd, "%s simulate --model %s/models/normal.yaml --time 1 --quiet "
             "--out %s > %s/long_out.txt 2>&1", gait, root, longdir, dir);
    rc = system(cmd);
    CHECK(WEXITSTATUS(rc) == 2, "a 1040-character --out: exit %d", WEXITSTATUS(rc));
    char *msg = read_in(dir, "long_out.txt");
    CHECK(msg && strstr(msg, "--out: a directory name of"), "a long --out: %s",
          msg ? msg : "(no message)");
    free(msg);
  }
  /* more samples than a run keeps (1e11 at 100 Hz): refused, with the reason */
  snprintf(cmd, sizeof cmd,
           "%s simulate --model %s/models/normal.yaml --time 1e9 --quiet > %s/long.txt 2>&1", gait,
           root, dir);
  rc = system(cmd);
  CHECK(WEXITSTATUS(rc) == 2, "--time 1e9 exit %d", WEXITSTATUS(rc));
  {
    char *msg = read_in(dir, "long.txt");
    CHECK(msg && strstr(msg, "1e+11 samples, more than the 1e+06 a run keeps"),
          "--time 1e9: %s", msg ? msg : "(no message)");
    free(msg);
  }
  /* A whole walk's torques (10 s, 1001 samples per leg) through gait muscles:
     at p = 3 the Ipopt method solves each leg as one NLP (fewer iterations
     than samples; solved row by row, a normal walk's right leg took 5 381),
     and at p = 8 on the flexible walker's prosthetic leg the exact method
     leaves no sample unsolved (its forces once missed the torques there
     without reaching the Ipopt fallback).  Both methods' fatigue agrees. */
  {
    const struct { const char *model; const char *p; } walk[] = {
      {"normal", "3"}, {"flexible-ankle", "8"}};
    for (int w = 0; w < 2; w++) {
      snprintf(cmd, sizeof cmd, "%s simulate --model %s/models/%s.yaml --quiet --no-muscles "
               "--out %s/walk_%d > /dev/null 2>&1", gait, root, walk[w].model, dir, w);
      rc = system(cmd);
      CHECK(rc != -1 && WEXITSTATUS(rc) == 0, "%s: 10 s walk exit %d", walk[w].model,
            WEXITSTATUS(rc));
      char total[2][128] = {"", ""};
      for (int solver = 0; solver < 2; solver++) {
        const char *sname = solver ? "ipopt" : "exact";
        char name[64];
        snprintf(name, sizeof name, "walk_%d_%s.txt", w, sname);
        snprintf(cmd, sizeof cmd, "%s muscles --torques %s/walk_%d/samples.csv --model "
                 "%s/models/%s.yaml --p %s --muscle-solver %s > %s/%s 2>&1", gait, dir, w, root,
                 walk[w].model, walk[w].p, sname, dir, name);
        rc = system(cmd);
        char *out = read_in(dir, name);
        CHECK(rc != -1 && WEXITSTATUS(rc) == 0 && out, "%s p %s %s: exit %d", walk[w].model,
              walk[w].p, sname, WEXITSTATUS(rc));
        for (int leg = 0; out && leg < 2; leg++) {
          const char *l = strstr(out, leg ? "\nleft leg: 1001 samples: " :
                                            "\nright leg: 1001 samples: ");
          const char *it = l ? strstr(l, " iterations") : NULL;
          const char *num = it;
          while (num && num > l && num[-1] >= '0' && num[-1] <= '9')
            num--;
          const long iters = it && num < it ? strtol(num, NULL, 10) : -1;
          CHECK(l && strstr(l, "1001 solved") && iters > 0, "%s p %s %s, %s leg: %.300s",
                walk[w].model, walk[w].p, sname, leg ? "left" : "right", l ? l : out);
          if (solver == 1 && !strcmp(walk[w].p, "3"))
            CHECK(iters > 0 && iters < 1001, "%s %s leg: %ld Ipopt iterations for 1001 samples "
                  "(solved row by row, not as one NLP)", walk[w].model, leg ? "left" : "right",
                  iters);
        }
        const char *t = out ? strstr(out, "total fatigue, all legs: ") : NULL;
        if (t)
          snprintf(total[solver], sizeof total[solver], "%.*s", (int)strcspn(t, "\n"), t);
        free(out);
      }
      CHECK(total[0][0] && !strcmp(total[0], total[1]) && !strstr(total[0], "solved rows only"),
            "%s p %s: exact '%s', ipopt '%s'", walk[w].model, walk[w].p, total[0], total[1]);
    }
  }
  snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
  if (system(cmd) != 0)
    fprintf(stderr, "could not remove %s\n", dir);
  printf("%s: %d failures\n", failures ? "FAIL" : "ok", failures);
  return failures ? 1 : 0;
}
