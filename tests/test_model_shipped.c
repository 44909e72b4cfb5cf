/* test_model_shipped.c — the shipped model files against independent oracles:
 * the thesis's printed tables (typed in here from the thesis, not from the
 * model files), the reference CSV files in the data directory (read here), and
 * closed forms for the test pendulums.  Also: the three walker models agree on
 * every number they share.
 *
 * Not oracles: the values the walkers were tuned to (contact stiffness and
 * damping, slip speed, joint gains, the SACH weld angle; docs/model-notes.md)
 * are pinned with PIN, which counts them apart.  A pin fails only when the file
 * is edited, and says so: the docs' measured numbers then need a new run.
 *
 *   test_model_shipped SOURCE_DIR DATA_DIR      (exit 77 when DATA_DIR is missing)
 */
#include "gm_model.h"
#include "gu_util.h"

#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PI 3.14159265358979323846
#define DEG (PI / 180.0)

static int failures, checks;

#define CHECK(cond, ...)                                                       \
  do {                                                                         \
    checks++;                                                                  \
    if (!(cond)) {                                                             \
      failures++;                                                              \
      fprintf(stderr, "FAIL %s:%d: ", __FILE__, __LINE__);                     \
      fprintf(stderr, __VA_ARGS__);                                            \
      fprintf(stderr, "\n");                                                   \
    }                                                                          \
  } while (0)
#define NEAR(a, b, tol) (fabs((a) - (b)) <= (tol))
/* a regression pin of a tuned value (above) */
static int pins;
#define PIN(cond, ...)                                                         \
  do {                                                                         \
    pins++;                                                                    \
    CHECK(cond, "tuned value edited (docs/model-notes.md): " __VA_ARGS__);     \
  } while (0)

/* ---- a small CSV reader (comment lines start with '#') ------------------- */

#define CSV_ROWS 256
#define CSV_COLS 32
typedef struct csv {
  char *buf;
  int ncol, nrow;
  char *head[CSV_COLS];
  char *cell[CSV_ROWS][CSV_COLS];
} csv;

static int split(char *line, char **out) {
  int n = 0;
  out[n++] = line;
  for (char *p = line; *p && n < CSV_COLS; p++)
    if (*p == ',') { *p = 0; out[n++] = p + 1; }
  return n;
}

static csv *csv_read(const char *dir, const char *name) {
  char path[1024];
  snprintf(path, sizeof path, "%s/%s", dir, name);
  size_t len;
  csv *c = calloc(1, sizeof *c);
  c->buf = gu_read_file(path, &len);
  if (!c->buf) {
    fprintf(stderr, "cannot read %s\n", path);
    exit(1);
  }
  int header = 1;
  for (char *line = strtok(c->buf, "\r\n"); line; line = strtok(NULL, "\r\n")) {
    if (line[0] == '#' || line[0] == 0) continue;
    if (header) { c->ncol = split(line, c->head); header = 0; continue; }
    if (c->nrow < CSV_ROWS) split(line, c->cell[c->nrow++]);
  }
  return c;
}

static int csv_col(const csv *c, const char *name) {
  for (int i = 0; i < c->ncol; i++)
    if (strcmp(c->head[i], name) == 0) return i;
  fprintf(stderr, "column %s missing\n", name);
  exit(1);
}

/* Row whose column `key` equals `val` (and `key2` equals `val2` if given). */
static int csv_row(const csv *c, const char *key, const char *val, const char *key2, const char *val2) {
  int k = csv_col(c, key), k2 = key2 ? csv_col(c, key2) : -1;
  for (int r = 0; r < c->nrow; r++)
    if (strcmp(c->cell[r][k], val) == 0 && (k2 < 0 || strcmp(c->cell[r][k2], val2) == 0)) return r;
  fprintf(stderr, "row %s=%s missing\n", key, val);
  exit(1);
}

static double csv_num(const csv *c, int row, const char *col) { return atof(c->cell[row][csv_col(c, col)]); }

static void csv_free(csv *c) {
  free(c->buf);
  free(c);
}

/* ---- helpers ------------------------------------------------------------- */

static gm_model *load(const char *src, const char *rel) {
  char path[1024], err[512];
  snprintf(path, sizeof path, "%s/%s", src, rel);
  gm_model *m = malloc(sizeof *m);
  int rc = gm_model_load(path, m, err, sizeof err);
  CHECK(rc == 0, "%s does not load: %s", rel, err);
  if (rc) exit(1);
  /* the hash is FNV-1a 64 of the bytes: recomputed here from its definition */
  size_t len;
  char *text = gu_read_file(path, &len);
  uint64_t h = 0xcbf29ce484222325ull;
  for (size_t i = 0; i < len; i++) h = (h ^ (unsigned char)text[i]) * 0x100000001b3ull;
  CHECK(m->file_hash == h, "%s: file_hash", rel);
  gm_model *m2 = malloc(sizeof *m2);
  CHECK(gm_model_load_mem(path, text, len, m2, err, sizeof err) == 0 && memcmp(m, m2, sizeof *m) == 0,
        "%s: gm_model_load_mem differs from gm_model_load", rel);
  free(m2);
  free(text);
  return m;
}

static const gm_body *body(const gm_model *m, const char *name) {
  int i = gm_model_body(m, name);
  CHECK(i >= 0, "%s: no body %s", m->name, name);
  if (i < 0) exit(1);
  return &m->bodies[i];
}

/* Moment arm (m) of muscle `mu` about the joint named `joint`, 0 if not crossed. */
static double arm(const gm_model *m, const gm_muscle *mu, const char *joint) {
  for (int j = 0; j < mu->njoint; j++)
    if (strcmp(m->bodies[mu->joint_body[j]].joint_name, joint) == 0) return mu->arm[j];
  return 0.0;
}

/* ---- the thesis's tables, typed from the thesis -------------------------- */

static const struct { const char *body; double mass, izz, length_mm; } TABLE_4_2[] = {
  {"head", 5.03, 2.70e-2, 256},        {"neck", 1.30, 2.61e-3, 145},
  {"torso", 21.63, 1.74e-1, 348},      {"central_torso", 7.47, 4.94e-2, 77},
  {"lower_torso", 8.63, 6.77e-2, 92},  {"r_thigh", 7.88, 1.49e-1, 440},
  {"r_shank", 3.54, 3.96e-2, 376},     {"r_foot", 2.05, 8.53e-3, 220},
};

/* Table 5.1 as printed (cm, thesis sign convention), with the CSV group name. */
static const struct { const char *muscle, *csv_group; double hip, knee, ankle; } TABLE_5_1[] = {
  {"rectus_femoris", "rectus_femoris", -4.0, -4.5, 0.0},
  {"biceps_femoris_long", "biceps_femoris_long_head_hamstrings", 9.0, 4.5, 0.0},
  {"vasti", "vasti", 0.0, -4.5, 0.0},
  {"biceps_femoris_short", "biceps_femoris_short_head", 0.0, 4.5, 0.0},
  {"iliacus", "iliacus_iliopsoas", -2.5, 0.0, 0.0},
  {"gluteus", "gluteus_maximus", 10.0, 0.0, 0.0},
  {"gastroc", "gastrocnemius", 0.0, 6.5, 6.0},
  {"tibialis_anterior", "tibialis_anterior", 0.0, 0.0, -4.5},
  {"soleus", "soleus", 0.0, 0.0, 6.0},
};

/* ---- checks -------------------------------------------------------------- */

static void check_structure(const gm_model *m, int nmuscle_per_leg, const char *ankle_type) {
  CHECK(m->nbody == 11, "%s: %d bodies", m->name, m->nbody);
  CHECK(m->bodies[0].parent == -1 && m->bodies[0].joint == GM_JOINT_ROOT, "%s: body 0 is the free root",
        m->name);
  for (int i = 1; i < m->nbody; i++)
    CHECK(m->bodies[i].parent >= 0 && m->bodies[i].parent < i, "%s: %s listed before its parent", m->name,
          m->bodies[i].name);
  /* root, upper body, right leg, left leg */
  static const char *const order[] = {"lower_torso", "central_torso", "torso", "neck", "head", "r_thigh",
                                      "r_shank", "r_foot", "l_thigh", "l_shank", "l_foot"};
  for (int i = 0; i < 11; i++)
    CHECK(strcmp(m->bodies[i].name, order[i]) == 0, "%s: body %d is %s, expected %s", m->name, i,
          m->bodies[i].name, order[i]);
  for (int i = 1; i <= 4; i++)
    CHECK(m->bodies[i].joint == GM_JOINT_WELD && !m->bodies[i].weld_reaction && m->bodies[i].weld_angle == 0.0,
          "%s: %s is lumped into the trunk", m->name, m->bodies[i].name);
  static const char *const sides[] = {"r_", "l_"};
  for (int s = 0; s < 2; s++) {
    char n[64];
    const char *gen[] = {"hip", "knee", "ankle"};
    for (int j = 0; j < 3; j++) {
      snprintf(n, sizeof n, "%s%s", sides[s], gen[j]);
      int b = gm_model_joint(m, n);
      CHECK(b >= 0, "%s: joint %s", m->name, n);
      if (b < 0) continue;
      CHECK(m->bodies[b].side == (s == 0 ? 1 : -1), "%s: side of %s", m->name, n);
      const char *want = j < 2 ? "driven" : ankle_type;
      CHECK(strcmp(gm_joint_type_name(m->bodies[b].joint), want) == 0, "%s: %s is %s, expected %s", m->name, n,
            gm_joint_type_name(m->bodies[b].joint), want);
      CHECK(m->bodies[b].actuated == (strcmp(want, "driven") == 0), "%s: %s actuated flag", m->name, n);
    }
  }
  CHECK(m->ncontact == 4, "%s: %d contacts", m->name, m->ncontact);
  CHECK(m->nmuscle == 2 * nmuscle_per_leg, "%s: %d muscles", m->name, m->nmuscle);
  for (int i = 0; i < m->nmuscle; i++)
    CHECK(m->muscles[i].side == (m->muscles[i].name[0] == 'r' ? 1 : -1), "%s: side of %s", m->name,
          m->muscles[i].name);
}

static void check_segments(const gm_model *m, const char *data) {
  double total = 0, table_total = 0;
  for (size_t i = 0; i < sizeof TABLE_4_2 / sizeof TABLE_4_2[0]; i++) {
    const gm_body *b = body(m, TABLE_4_2[i].body);
    CHECK(NEAR(b->mass, TABLE_4_2[i].mass, 1e-12), "%s: mass of %s", m->name, b->name);
    CHECK(NEAR(b->izz, TABLE_4_2[i].izz, 1e-12), "%s: izz of %s", m->name, b->name);
    CHECK(NEAR(b->length, TABLE_4_2[i].length_mm * 1e-3, 1e-12), "%s: length of %s", m->name, b->name);
    table_total += TABLE_4_2[i].mass * (b->side ? 2 : 1);
  }
  for (int i = 0; i < m->nbody; i++) total += m->bodies[i].mass;
  CHECK(NEAR(total, table_total, 1e-9) && NEAR(total, 71.0, 1e-9), "%s: total mass %g", m->name, total);
  CHECK(body(m, "r_thigh")->mass == 7.88, "%s: thigh mass 7.88", m->name);
  /* left copies equal right */
  const char *legb[] = {"thigh", "shank", "foot"};
  for (int i = 0; i < 3; i++) {
    char r[32], l[32];
    snprintf(r, sizeof r, "r_%s", legb[i]);
    snprintf(l, sizeof l, "l_%s", legb[i]);
    const gm_body *br = body(m, r), *bl = body(m, l);
    CHECK(br->mass == bl->mass && br->izz == bl->izz && br->com[0] == bl->com[0] && br->com[1] == bl->com[1] &&
          br->joint_pos[1] == bl->joint_pos[1] && br->joint == bl->joint,
          "%s: %s and %s differ", m->name, r, l);
  }
  /* joints at the segment ends: knee one thigh length below the hip, ankle one shank length below the knee */
  CHECK(NEAR(body(m, "r_shank")->joint_pos[1], -body(m, "r_thigh")->length, 1e-12), "%s: knee position", m->name);
  CHECK(NEAR(body(m, "r_foot")->joint_pos[1], -body(m, "r_shank")->length, 1e-12), "%s: ankle position", m->name);
  CHECK(body(m, "r_thigh")->joint_pos[0] == 0 && body(m, "r_thigh")->joint_pos[1] == 0, "%s: hip at the root origin",
        m->name);

  /* Winter Table 4.1 COM fractions */
  csv *a = csv_read(data, "anthropometry_winter_table4_1.csv");
  double fth = csv_num(a, csv_row(a, "segment", "Thigh", NULL, NULL), "COM_from_proximal");
  double fsh = csv_num(a, csv_row(a, "segment", "Leg", NULL, NULL), "COM_from_proximal");
  double fft = csv_num(a, csv_row(a, "segment", "Foot", NULL, NULL), "COM_from_proximal");
  CHECK(NEAR(body(m, "r_thigh")->com[1], -fth * 0.440, 1e-9) && body(m, "r_thigh")->com[0] == 0,
        "%s: thigh COM", m->name);
  CHECK(NEAR(body(m, "r_shank")->com[1], -fsh * 0.376, 1e-9), "%s: shank COM", m->name);
  double hat_frac = csv_num(a, csv_row(a, "segment", "HAT", NULL, NULL), "COM_from_proximal");
  csv_free(a);

  /* heel and toe: the A-scaled row of foot_contact_points.csv; foot COM half way to the toe point */
  csv *f = csv_read(data, "foot_contact_points.csv");
  const char *src = "A_gait2d_scaled_to_0.22m";
  int rh = csv_row(f, "source", src, "point", "heel"), rt = csv_row(f, "source", src, "point", "toe");
  const char *feet[] = {"r_", "l_"};
  for (int s = 0; s < 2; s++) {
    char hn[16], tn[16], fn[16];
    snprintf(hn, sizeof hn, "%sheel", feet[s]);
    snprintf(tn, sizeof tn, "%stoe", feet[s]);
    snprintf(fn, sizeof fn, "%sfoot", feet[s]);
    int ih = gm_model_contact(m, hn), it = gm_model_contact(m, tn);
    CHECK(ih >= 0 && it >= 0, "%s: contacts %s %s", m->name, hn, tn);
    if (ih < 0 || it < 0) continue;
    const gm_contact *h = &m->contacts[ih], *t = &m->contacts[it];
    CHECK(h->body == gm_model_body(m, fn) && t->body == gm_model_body(m, fn), "%s: contacts on %s", m->name, fn);
    CHECK(NEAR(h->pos[0], csv_num(f, rh, "x_m"), 1e-12) && NEAR(h->pos[1], csv_num(f, rh, "y_m"), 1e-12),
          "%s: heel point", m->name);
    CHECK(NEAR(t->pos[0], csv_num(f, rt, "x_m"), 1e-12) && NEAR(t->pos[1], csv_num(f, rt, "y_m"), 1e-12),
          "%s: toe point", m->name);
  }
  const gm_body *foot = body(m, "r_foot");
  CHECK(NEAR(foot->com[0], fft * csv_num(f, rt, "x_m"), 1e-9) && NEAR(foot->com[1], fft * csv_num(f, rt, "y_m"), 1e-9),
        "%s: foot COM", m->name);
  CHECK(NEAR(hypot(csv_num(f, rt, "x_m") - csv_num(f, rh, "x_m"), 0), foot->length, 1e-3),
        "%s: heel to toe = foot length", m->name);
  csv_free(f);

  /* the lumped upper body: COM within 5 % of the HAT length of Winter's HAT COM */
  double mm = 0, my = 0, y0 = 0, hat_len = 0;
  for (int i = 0; i <= 4; i++) {
    const gm_body *b = &m->bodies[i];
    y0 += b->joint_pos[1];
    mm += b->mass;
    my += b->mass * (y0 + b->com[1]);
    if (i <= 2) hat_len += b->length; /* hips to shoulders */
  }
  CHECK(fabs(my / mm - hat_frac * hat_len) < 0.05 * hat_len, "%s: lumped trunk COM %.3f vs Winter HAT %.3f",
        m->name, my / mm, hat_frac * hat_len);
}

static void check_muscles(const gm_model *m, const char *data) {
  csv *c = csv_read(data, "muscle_strength_9groups.csv");
  for (size_t i = 0; i < sizeof TABLE_5_1 / sizeof TABLE_5_1[0]; i++) {
    const char *sides[] = {"r_", "l_"};
    for (int s = 0; s < 2; s++) {
      char n[64], hip[16], knee[16], ankle[16];
      snprintf(n, sizeof n, "%s%s", sides[s], TABLE_5_1[i].muscle);
      snprintf(hip, sizeof hip, "%ship", sides[s]);
      snprintf(knee, sizeof knee, "%sknee", sides[s]);
      snprintf(ankle, sizeof ankle, "%sankle", sides[s]);
      int k = gm_model_muscle(m, n);
      int crosses_ankle = TABLE_5_1[i].ankle != 0.0;
      int ankle_driven = gm_model_joint(m, ankle) >= 0 && m->bodies[gm_model_joint(m, ankle)].joint == GM_JOINT_DRIVEN;
      if (!ankle_driven && crosses_ankle) {
        CHECK(k < 0, "%s: %s crosses the prosthetic ankle and must be removed", m->name, n);
        continue;
      }
      CHECK(k >= 0, "%s: muscle %s missing", m->name, n);
      if (k < 0) continue;
      const gm_muscle *mu = &m->muscles[k];
      int row = csv_row(c, "thesis_group", TABLE_5_1[i].csv_group, NULL, NULL);
      double fmax = csv_num(c, row, "Fmax_gait10dof18musc_N");
      CHECK(mu->fmax == fmax, "%s: %s fmax %g, CSV %g", m->name, n, mu->fmax, fmax);
      /* PCSA = Fmax / 25 N/cm^2 = Fmax / 2.5e5 N/m^2; the file's cm^2 values carry 2 decimals */
      CHECK(NEAR(mu->pcsa, fmax / 2.5e5, 0.005e-4 + 1e-15), "%s: %s pcsa %g m^2, Fmax/25N/cm^2 = %g", m->name, n,
            mu->pcsa, fmax / 2.5e5);
      /* Table 5.1 is clockwise-positive (hip extension, knee flexion, ankle
         plantarflexion); the model is counter-clockwise-positive: negate, cm -> m */
      CHECK(NEAR(arm(m, mu, hip), -0.01 * TABLE_5_1[i].hip, 1e-12) &&
            NEAR(arm(m, mu, knee), -0.01 * TABLE_5_1[i].knee, 1e-12) &&
            NEAR(arm(m, mu, ankle), -0.01 * TABLE_5_1[i].ankle, 1e-12),
            "%s: %s moment arms", m->name, n);
      int nz = (TABLE_5_1[i].hip != 0) + (TABLE_5_1[i].knee != 0) + (TABLE_5_1[i].ankle != 0);
      CHECK(mu->njoint == nz, "%s: %s crosses %d joints, Table 5.1 %d", m->name, n, mu->njoint, nz);
    }
  }
  csv_free(c);
  /* physiology, in the model convention (hip + flexion, knee + extension, ankle + dorsiflexion) */
  CHECK(arm(m, &m->muscles[gm_model_muscle(m, "r_gluteus")], "r_hip") < 0, "gluteus extends the hip");
  CHECK(arm(m, &m->muscles[gm_model_muscle(m, "r_iliacus")], "r_hip") > 0, "iliacus flexes the hip");
  CHECK(arm(m, &m->muscles[gm_model_muscle(m, "r_vasti")], "r_knee") > 0, "vasti extend the knee");
  CHECK(arm(m, &m->muscles[gm_model_muscle(m, "r_biceps_femoris_short")], "r_knee") < 0, "BFsh flexes the knee");
  if (gm_model_muscle(m, "r_soleus") >= 0) {
    CHECK(arm(m, &m->muscles[gm_model_muscle(m, "r_soleus")], "r_ankle") < 0, "soleus plantarflexes");
    CHECK(arm(m, &m->muscles[gm_model_muscle(m, "r_tibialis_anterior")], "r_ankle") > 0, "TA dorsiflexes");
  }
}

/* q(t) = sign * theta(t) + offset against Winter's angles in the model convention. */
static void check_trajectories(const gm_model *m, const char *data) {
  csv *st = csv_read(data, "winter2009_appendixA_stride_summary.csv");
  double period = csv_num(st, csv_row(st, "quantity", "stride_period_s", NULL, NULL), "value");
  csv_free(st);
  CHECK(m->sim.period == period, "%s: period %g, Winter %g", m->name, m->sim.period, period);
  CHECK(m->sim.left_phase == 0.5, "%s: left leg half a period later (Eq. 3.6)", m->name);
  csv *w = csv_read(data, "winter2009_appendixA_joint_angles_grf.csv");
  /* Winter: hip + flexion, knee + flexion, ankle + dorsiflexion; model: hip +
     flexion, knee + extension, ankle + dorsiflexion */
  const struct { const char *joint, *col; double to_model; } J[] = {
    {"hip", "hip_deg", 1.0}, {"knee", "knee_deg", -1.0}, {"ankle", "ankle_deg", 1.0}};
  for (int j = 0; j < 3; j++) {
    int t = gm_model_traj(m, J[j].joint);
    if (t < 0) {
      CHECK(strcmp(J[j].joint, "ankle") == 0 && m->bodies[gm_model_joint(m, "r_ankle")].joint != GM_JOINT_DRIVEN,
            "%s: no trajectory for %s", m->name, J[j].joint);
      continue;
    }
    const gm_trajectory *tr = &m->traj[t];
    CHECK(tr->nharm == 5 && tr->nbody == 2 && tr->body[0] == gm_model_body(m, j == 0 ? "r_thigh" : j == 1 ? "r_shank" : "r_foot") &&
          tr->body[1] == gm_model_body(m, j == 0 ? "l_thigh" : j == 1 ? "l_shank" : "l_foot"),
          "%s: %s trajectory shape", m->name, J[j].joint);
    double se = 0, emax = 0;
    int n = 0;
    for (int r = 0; r < w->nrow; r++) {
      int frame = atoi(w->cell[r][csv_col(w, "frame")]);
      if (frame < 28 || frame > 97) continue;
      double tt = csv_num(w, r, "t_from_HCR_s"), th = tr->c0;
      for (int k = 0; k < tr->nharm; k++)
        th += tr->a[k] * sin(2 * PI * (k + 1) * tt / m->sim.period) + tr->b[k] * cos(2 * PI * (k + 1) * tt / m->sim.period);
      /* The hip pattern is the thigh's absolute angle when the controller
         tracks it in world angles (hip_absolute, docs/model-notes.md):
         model hip q = thigh_seg_deg - 90.  The ankle offset is a documented
         zero shift (flat mid-stance foot), checked in check_numbers. */
      double q = tr->sign * th, ref = J[j].to_model * csv_num(w, r, J[j].col) * DEG;
      if (j == 0 && m->ctrl.hip_absolute) ref = (csv_num(w, r, "thigh_seg_deg") - 90.0) * DEG;
      se += (q - ref) * (q - ref);
      emax = fmax(emax, fabs(q - ref));
      n++;
    }
    double rms = sqrt(se / n);
    /* The pattern is not a fit of Winter's angles but of the inverse kinematics
       of his markers on this model's leg, refitted for a consistent kinematic
       walk (gait fit --joint-def ik --ik direction --consistent; reproduced
       exactly by tests/test_fit_ik.c; docs/model-notes.md, "Fourth attempt").
       It stays near Winter's angles: measured rms 2.02 / 3.98 / 7.23 deg, max
       5.42 / 11.03 / 10.45 deg (hip, knee, ankle).  The ankle differs most: its
       zero is our heel-toe line level, Winter's the foot at right angles to the
       shank (the old pattern needed +4.3 deg of offset for a flat foot). */
    const double rms_max[3] = {2.5, 4.5, 8.0}, e_max[3] = {6.0, 12.0, 11.0};
    CHECK(n == 70 && rms < rms_max[j] * DEG && emax < e_max[j] * DEG,
          "%s: %s trajectory vs Winter: rms %.2f deg, max %.2f deg", m->name, J[j].joint, rms / DEG,
          emax / DEG);
  }
  csv_free(w);
}

static void check_numbers(const gm_model *m) {
  /* Table 4.1 */
  /* k tuned (printed 2.0e6: 2 cm static sinking, the swing toe catches; the
     mm reading 7.96e9 gives rigid 10-20 BW impacts), v_slip 0.01 (0.1 lets
     the stance foot creep): docs/model-notes.md; k 1.0e7 and cmax 350
     (printed 1500) tuned with the walking controller of the fifth attempt */
  CHECK(m->contact.e == 2.2 && m->contact.dmax == 0.001 && m->contact.mu == 0.4,
        "%s: contact law, Table 4.1's e, dmax and mu", m->name);
  PIN(m->contact.k == 1.0e7 && m->contact.cmax == 350 && m->contact.v_slip == 0.01,
      "%s: contact k, cmax, v_slip", m->name);
  {
    int ta = gm_model_traj(m, "ankle");
    /* offsets 0: the IK pattern's ankle zero is the model foot's heel-toe
       line along Winter's heel-toe marker line (docs/model-notes.md, "Fourth
       attempt"; the Table A.2-based pattern needed +0.075 rad) */
    if (ta >= 0) CHECK(m->traj[ta].offset == 0.0, "%s: ankle offset", m->name);
    int th = gm_model_traj(m, "hip"), tk = gm_model_traj(m, "knee");
    CHECK(th >= 0 && tk >= 0 && m->traj[th].offset == 0 && m->traj[tk].offset == 0, "%s: hip, knee offsets", m->name);
  }
  /* The hip gains of the fifth attempt (docs/model-notes.md; Table 6.2 read
     per radian, 2625/19.4, 1984/12.5, 1996/27.5 at gain_scale 0.3, did not
     walk on the contact-consistent pattern); the knee and ankle gains of the
     eighth attempt, one set for the three walkers (check_agree) */
  const struct { const char *j; double kp, kd; } G[] = {{"hip", 6000, 75}, {"knee", 693.9, 103.8}, {"ankle", 243.7, 3.206}};
  for (int i = 0; i < 3; i++) {
    int t = gm_model_traj(m, G[i].j);
    if (t >= 0)
      PIN(m->ctrl.kp[t] == G[i].kp && m->ctrl.kd[t] == G[i].kd, "%s: %s gains", m->name, G[i].j);
  }
  /* Table 6.1, printed per degree, stored per radian */
  /* the loops of Eq. 6.2-6.3 are off (they destabilise at every gain tried,
     docs/model-notes.md); their gains stay the thesis's for the optimiser */
  /* v_des: tuned with the clock loop (eighth attempt; the thesis's 1.2 m/s
     let the SACH walker fall), not faster than the thesis's, not below the
     verdict's 0.8 */
  CHECK(m->ctrl.enabled == 0 && m->ctrl.v_des >= 0.8 && m->ctrl.v_des <= 1.2,
        "%s: balance off, v_des %g", m->name, m->ctrl.v_des);
  CHECK(m->ctrl.gain_scale == 1.0 && m->ctrl.hip_absolute == 1 && m->ctrl.trunk_servo == 1,
        "%s: walking extensions (gain_scale 1, hip_absolute, trunk_servo)", m->name);
  CHECK(NEAR(m->ctrl.kp_pitch, 0.01 / DEG, 1e-6) && NEAR(m->ctrl.ki_pitch, 2.65 / DEG, 1e-4) &&
        NEAR(m->ctrl.kp_vel, 3.75 * DEG, 1e-8) && NEAR(m->ctrl.ki_vel, 0.27 * DEG, 1e-9),
        "%s: Table 6.1 gains in SI", m->name);
  CHECK(m->sim.t_end == 10 && m->sim.rtol == 1e-5 && m->sim.out_rate == 100 && m->sim.gravity == 9.81 &&
        m->sim.atol > 0, "%s: simulation", m->name);
}

/* Every number the prosthetic model shares with the normal one is the same. */
static void check_agree(const gm_model *n, const gm_model *p) {
  for (int i = 0; i < n->nbody; i++) {
    const gm_body *a = &n->bodies[i], *b = body(p, a->name);
    int ankle = strstr(a->joint_name, "ankle") != NULL;
    CHECK(a->mass == b->mass && a->izz == b->izz && a->length == b->length && a->com[0] == b->com[0] &&
          a->com[1] == b->com[1] && a->joint_pos[0] == b->joint_pos[0] && a->joint_pos[1] == b->joint_pos[1] &&
          strcmp(a->joint_name, b->joint_name) == 0 && a->side == b->side &&
          strcmp(n->bodies[a->parent < 0 ? 0 : a->parent].name, p->bodies[b->parent < 0 ? 0 : b->parent].name) == 0 &&
          (ankle || (a->joint == b->joint && a->weld_angle == b->weld_angle)),
          "%s vs %s: body %s differs", n->name, p->name, a->name);
  }
  CHECK(p->nbody == n->nbody && p->ncontact == n->ncontact, "%s: body/contact count", p->name);
  for (int i = 0; i < n->ncontact; i++) {
    int j = gm_model_contact(p, n->contacts[i].name);
    CHECK(j >= 0 && p->contacts[j].pos[0] == n->contacts[i].pos[0] && p->contacts[j].pos[1] == n->contacts[i].pos[1] &&
          strcmp(p->bodies[p->contacts[j].body].name, n->bodies[n->contacts[i].body].name) == 0,
          "%s: contact %s differs", p->name, n->contacts[i].name);
  }
  for (int i = 0; i < p->nmuscle; i++) {
    const gm_muscle *b = &p->muscles[i];
    int j = gm_model_muscle(n, b->name);
    CHECK(j >= 0, "%s: muscle %s not in %s", p->name, b->name, n->name);
    if (j < 0) continue;
    const gm_muscle *a = &n->muscles[j];
    int same = a->pcsa == b->pcsa && a->fmax == b->fmax && a->njoint == b->njoint && a->side == b->side;
    for (int k = 0; same && k < a->njoint; k++)
      same = a->arm[k] == b->arm[k] &&
             strcmp(n->bodies[a->joint_body[k]].joint_name, p->bodies[b->joint_body[k]].joint_name) == 0;
    CHECK(same, "%s: muscle %s differs", p->name, b->name);
  }
  CHECK(memcmp(&n->contact, &p->contact, sizeof n->contact) == 0, "%s: contact law differs", p->name);
  {
    /* the settling time is the walker's own (docs/model-notes.md, seventh attempt) */
    gm_sim a = n->sim, b = p->sim;
    a.settle = b.settle = 0.0;
    CHECK(memcmp(&a, &b, sizeof a) == 0, "%s: simulation differs", p->name);
  }
  for (int i = 0; i < p->ntraj; i++) {
    const gm_trajectory *b = &p->traj[i];
    int j = gm_model_traj(n, b->joint);
    CHECK(j >= 0, "%s: trajectory %s", p->name, b->joint);
    if (j < 0) continue;
    const gm_trajectory *a = &n->traj[j];
    int same = a->nharm == b->nharm && a->c0 == b->c0 && a->sign == b->sign && a->offset == b->offset;
    for (int k = 0; same && k < a->nharm; k++) same = a->a[k] == b->a[k] && a->b[k] == b->b[k];
    CHECK(same, "%s: trajectory %s differs", p->name, b->joint);
  }
  /* The controller: one set of values for the three walkers, as in the
     thesis (Tables 6.1, 6.2 tuned once, 6.3.2); since the eighth attempt
     (docs/model-notes.md) our extensions' tuned values too.  Every balance
     field and the stance gains are the same; the joint gains of each
     trajectory the prosthetic walker has (its ankle has none). */
  CHECK(memcmp(&n->ctrl, &p->ctrl, offsetof(gm_controller, kp)) == 0,
"%s: balance controller values differ from %s's", p->name, n->name);
  for (int i = 0; i < p->ntraj; i++) {
    int j = gm_model_traj(n, p->traj[i].joint);
    CHECK(j >= 0 && n->ctrl.kp[j] == p->ctrl.kp[i] && n->ctrl.kd[j] == p->ctrl.kd[i],
          "%s: %s gains differ from %s's", p->name, p->traj[i].joint, n->name);
  }
}

/* Thesis 4.1.5.1: peak ankle torque / peak deflection.  Since the fifth
 * attempt from the normal walker (119.5 N m over 0.5660 rad, docs/model-notes.md;
 * re-measured by bench_sim_probe), no longer from Winter's data (89.8 N m over
 * 27.4 deg, 187.8 N m/rad), which is still computed and reported.  Rest angle:
 * the pattern's ankle angle over its flat-foot phase (0.12). */
static void check_flexible_ankle(const gm_model *m, const char *data) {
  csv *mo = csv_read(data, "winter2009_appendixA_joint_moments_every3rd.csv");
  double peak = 0;
  for (int r = 0; r < mo->nrow; r++) peak = fmax(peak, csv_num(mo, r, "M_ankle_plantarflexor_Nm"));
  csv_free(mo);
  csv *w = csv_read(data, "winter2009_appendixA_joint_angles_grf.csv");
  double lo = 1e9, hi = -1e9;
  for (int r = 0; r < w->nrow; r++) {
    int frame = atoi(w->cell[r][csv_col(w, "frame")]);
    if (frame < 28 || frame > 97) continue;
    lo = fmin(lo, csv_num(w, r, "ankle_deg"));
    hi = fmax(hi, csv_num(w, r, "ankle_deg"));
  }
  csv_free(w);
  double k = peak / ((hi - lo) * DEG);
  /* The thesis's rule (4.1.5.1) gives the normal walker's 211.1 N m/rad
     (Winter's data: k above); the shipped values were tuned with the
     walker's controller (docs/model-notes.md, seventh attempt): a passive
     spring-damper stiffer than the rule, resting near the flat-foot angle. */
  printf("flexible ankle: Winter peak moment / range = %.1f N m/rad (rule on the normal walker: 211.1)\n", k);
  for (int s = 0; s < 2; s++) {
    const gm_body *b = body(m, s ? "l_foot" : "r_foot");
    CHECK(b->joint == GM_JOINT_PASSIVE && b->spring_k >= 211.1 && b->spring_k <= 5 * 211.1 &&
          b->spring_rest >= 0.0 && b->spring_rest <= 0.2 && b->spring_c >= 0,
          "flexible ankle stiffness %g (tuned; the rule's 211.1 .. 5 x), rest %g (0 .. 0.2 rad)",
          b->spring_k, b->spring_rest);
  }
  CHECK(gm_model_ncoord(m) == 9 && m->ntraj == 2, "flexible ankle: 9 coordinates, 2 trajectories");
}

static void check_pendulums(const char *src) {
  const double mass = 1.0, l = 2.0, g = 9.81;
  gm_model *p = load(src, "tests/models/pendulum.yaml");
  CHECK(strcmp(p->name, "pendulum") == 0 && p->nbody == 1 && gm_model_ncoord(p) == 1, "pendulum structure");
  const gm_body *rod = &p->bodies[0];
  CHECK(rod->joint == GM_JOINT_PIN && !rod->actuated && rod->parent == -1 && rod->joint_pos[0] == 0 &&
        rod->joint_pos[1] == 0, "pendulum pin");
  CHECK(rod->mass == mass && rod->length == l && NEAR(rod->izz, mass * l * l / 12, 1e-15) && rod->com[0] == 0 &&
        rod->com[1] == -l / 2, "pendulum: uniform rod hanging down");
  /* thesis Eq. 3.2: omega0 = sqrt(m g d / I) = 2.711 rad/s, I about the pin */
  double w0 = sqrt(mass * g * (l / 2) / (rod->izz + mass * l * l / 4));
  CHECK(NEAR(w0, 2.711, 0.002) && p->sim.gravity == g, "pendulum natural frequency %g", w0);
  CHECK(p->ncontact == 0 && p->nmuscle == 0 && p->ntraj == 0 && p->ctrl.enabled == 0, "pendulum has nothing else");
  free(p);

  gm_model *d = load(src, "tests/models/double_pendulum.yaml");
  CHECK(d->nbody == 2 && gm_model_ncoord(d) == 2 && d->bodies[1].parent == 0 &&
        d->bodies[1].joint == GM_JOINT_PASSIVE && d->bodies[1].spring_k == 0 && d->bodies[1].spring_c == 0 &&
        d->bodies[1].joint_pos[1] == -l && NEAR(d->bodies[1].izz, mass * l * l / 12, 1e-15),
        "double pendulum structure");
  free(d);

  gm_model *dr = load(src, "tests/models/driven_pendulum.yaml");
  CHECK(dr->nbody == 1 && dr->bodies[0].joint == GM_JOINT_PIN && dr->bodies[0].actuated && dr->ntraj == 1,
        "driven pendulum structure");
  /* thesis Eq. 3.3: theta = A cos(omega t), A = 5 deg, omega = 2.711 rad/s */
  const gm_trajectory *t = &dr->traj[0];
  CHECK(t->nbody == 1 && t->body[0] == 0 && t->nharm == 1 && t->c0 == 0 && t->a[0] == 0 &&
        NEAR(t->b[0], 5 * DEG, 1e-8) && NEAR(2 * PI / dr->sim.period, 2.711, 1e-6) && dr->sim.t_end == 6,
        "driven pendulum trajectory");
  free(dr);
}

int main(int argc, char **argv) {
  if (argc != 3) {
    fprintf(stderr, "usage: test_model_shipped SOURCE_DIR DATA_DIR\n");
    return 2;
  }
  const char *src = argv[1], *data = argv[2];
  char probe[1024];
  snprintf(probe, sizeof probe, "%s/muscle_strength_9groups.csv", data);
  FILE *f = fopen(probe, "r");
  if (!f) {
    fprintf(stderr, "reference data not found in %s: skipped\n", data);
    return 77;
  }
  fclose(f);

  gm_model *n = load(src, "models/normal.yaml");
  gm_model *fa = load(src, "models/flexible-ankle.yaml");
  gm_model *sa = load(src, "models/sach.yaml");
  CHECK(strcmp(n->name, "normal") == 0 && strcmp(fa->name, "flexible_ankle") == 0 && strcmp(sa->name, "sach") == 0,
        "model names");
  CHECK(gm_model_ncoord(n) == 9, "normal: 9 coordinates");
  CHECK(gm_model_ncoord(sa) == 7, "sach: 7 coordinates");
  check_structure(n, 9, "driven");
  check_structure(fa, 6, "passive");
  check_structure(sa, 6, "weld");
  gm_model *all[] = {n, fa, sa};
  for (int i = 0; i < 3; i++) {
    check_segments(all[i], data);
    check_muscles(all[i], data);
    check_trajectories(all[i], data);
    check_numbers(all[i]);
  }
  check_agree(n, fa);
  check_agree(n, sa);
  check_flexible_ankle(fa, data);
  for (int s = 0; s < 2; s++) {
    const gm_body *b = body(sa, s ? "l_foot" : "r_foot");
    CHECK(b->joint == GM_JOINT_WELD && b->weld_reaction == 1, "sach: ankle welded, reaction kept");
    PIN(b->weld_angle == 0.12, "sach: weld angle 0.12 (foot flat in mid-stance)");
  }
  check_pendulums(src);
  free(n);
  free(fa);
  free(sa);
  printf("test_model_shipped: %d checks (%d of them pins of tuned values), %d failures\n", checks,
         pins, failures);
  return failures ? 1 : 0;
}
