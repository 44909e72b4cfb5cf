/* test_model_errors.c — every class of bad model file gives exactly one message
 * "FILE:LINE: FIELD: what" naming the right line and field, and a non-zero
 * return; nothing crashes.
 *
 *   test_model_errors SOURCE_DIR
 *
 * Part 1: in-memory cases, each a valid base text with one edit.
 * Part 2: every file in tests/models/bad/, whose first line says what it
 *         expects: "# expect: LINE: FIELD: text".
 * Part 3: every prefix (in steps) of models/normal.yaml loads or fails with a
 *         well-formed message.
 */
#include "gm_model.h"
#include "gu_util.h"

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static int failures, checks;
static gm_model M; /* large: keep it off the stack */

#define HDR "name: t\nsimulation: {t_end: 1.0, rtol: 1.0e-6, atol: 1.0e-8, out_rate: 100, gravity: 9.81}\n"
/* lines 3-9 */
#define ROD                                                                    \
  "bodies:\n"                                                                  \
  "  - name: rod\n"                                                            \
  "    mass: 1.0\n"                                                            \
  "    izz: 0.1\n"                                                             \
  "    length: 1.0\n"                                                          \
  "    com: [0.0, -0.5]\n"                                                     \
  "    joint: {name: pin, type: pin, pos: [0.0, 0.0]}\n"
/* lines 10-16 when it follows HDR ROD */
#define BODY(name, parent, joint)                                              \
  "  - name: " name "\n"                                                       \
  "    parent: " parent "\n"                                                   \
  "    mass: 1.0\n"                                                            \
  "    izz: 0.1\n"                                                             \
  "    length: 1.0\n"                                                          \
  "    com: [0.0, -0.5]\n"                                                     \
  "    joint: {name: " joint ", type: passive, pos: [0.0, -1.0], k: 0, c: 0, rest: 0}\n"

/* the same rod with its pin driven */
#define ROD_DRIVEN                                                             \
  "bodies:\n"                                                                  \
  "  - name: rod\n"                                                            \
  "    mass: 1.0\n"                                                            \
  "    izz: 0.1\n"                                                             \
  "    length: 1.0\n"                                                          \
  "    com: [0.0, -0.5]\n"                                                     \
  "    joint: {name: pin, type: pin, pos: [0.0, 0.0], driven: true}\n"

static const char BASE[] = HDR ROD;

/* A legged base: lines 3-9 pelvis, 10 legs, 11 bodies, 12-18 thigh (hip at
 * 18), 19-25 shank (knee at 25), 26 contacts, 27 heel, 28 toe, 29 muscles,
 * 30-32 vasti, 33-35 gluteus, 36 contact_law. */
static const char LEGS[] =
    HDR
    "bodies:\n"
    "  - name: pelvis\n"
    "    mass: 1.0\n"
    "    izz: 0.1\n"
    "    length: 0.1\n"
    "    com: [0.0, 0.05]\n"
    "    joint: {name: root, type: root}\n"
    "legs:\n"
    "  bodies:\n"
    "    - name: thigh\n"
    "      parent: pelvis\n"
    "      mass: 1.0\n"
    "      izz: 0.1\n"
    "      length: 0.4\n"
    "      com: [0.0, -0.2]\n"
    "      joint: {name: hip, type: passive, pos: [0.0, 0.0], k: 0, c: 0, rest: 0}\n"
    "    - name: shank\n"
    "      parent: thigh\n"
    "      mass: 1.0\n"
    "      izz: 0.1\n"
    "      length: 0.4\n"
    "      com: [0.0, -0.2]\n"
    "      joint: {name: knee, type: passive, pos: [0.0, -0.4], k: 0, c: 0, rest: 0}\n"
    "  contacts:\n"
    "    - {name: heel, body: shank, pos: [0.0, -0.4]}\n"
    "    - {name: toe, body: shank, pos: [0.1, -0.4]}\n"
    "  muscles:\n"
    "    - name: vasti\n"
    "      pcsa_cm2: 200\n"
    "      arms_cm: {knee: 4.5}\n"
    "    - name: gluteus\n"
    "      pcsa_cm2: 77.76\n"
    "      arms_cm: {hip: -10.0}\n"
    "contact_law: {k: 1.0e6, e: 1.5, cmax: 100, dmax: 0.001, mu: 0.5, v_slip: 0.1, floor_y: 0}\n";

/* Driven pendulum base: 10 trajectories, 11 period, 12 joints, 13 pin,
 * 14 sign, 15 offset, 16 c0, 17 a, 18 b, 19 controller, 20 joints, 21 pin,
 * 22 balance, 23 enabled ... */
static const char DRIVEN[] =
    HDR ROD_DRIVEN
    "trajectories:\n"
    "  period: 2.0\n"
    "  joints:\n"
    "    pin:\n"
    "      sign: 1\n"
    "      offset: 0.0\n"
    "      c0: 0.0\n"
    "      a: [0.0]\n"
    "      b: [0.1]\n"
    "controller:\n"
    "  joints:\n"
    "    pin: {kp: 1000, kd: 10}\n"
    "  balance:\n"
    "    enabled: true\n"
    "    v_des: 1.2\n"
    "    kp_pitch: 0.5\n"
    "    ki_pitch: 150\n"
    "    kp_vel: 0.06\n"
    "    ki_vel: 0.005\n"
    "    theta1_nom: 0.0\n";

/* base with the first occurrence of `from` replaced by `to` (malloc'd). */
static char *subst(const char *base, const char *from, const char *to) {
  const char *p = from[0] ? strstr(base, from) : base;
  if (!p) {
    fprintf(stderr, "test bug: '%s' not in base\n", from);
    exit(2);
  }
  size_t n = strlen(base) - strlen(from) + strlen(to) + 1;
  char *s = malloc(n);
  size_t head = (size_t)(p - base);
  memcpy(s, base, head);
  strcpy(s + head, to);
  strcat(s, p + strlen(from));
  return s;
}

static void check_msg(const char *what, int rc, const char *err, const char *file, int line,
                      const char *field, const char *text) {
  char prefix[512];
  snprintf(prefix, sizeof prefix, "%s:%d: %s: ", file, line, field);
  checks++;
  int ok = rc != 0 && strncmp(err, prefix, strlen(prefix)) == 0 && strstr(err + strlen(prefix), text) &&
           !strchr(err, '\n');
  if (!ok) {
    failures++;
    fprintf(stderr, "FAIL %s\n  rc   %d\n  got  %s\n  want %s...%s\n", what, rc, err, prefix, text);
  }
}

static void expect_text(const char *what, const char *text, int line, const char *field, const char *msg) {
  char err[512] = "";
  int rc = gm_model_load_mem("case.yaml", text, strlen(text), &M, err, sizeof err);
  check_msg(what, rc, err, "case.yaml", line, field, msg);
}

static void expect_sub(const char *what, const char *base, const char *from, const char *to, int line,
                       const char *field, const char *msg) {
  char *s = subst(base, from, to);
  expect_text(what, s, line, field, msg);
  free(s);
}

static void expect_ok(const char *what, const char *text) {
  char err[512] = "";
  checks++;
  if (gm_model_load_mem("case.yaml", text, strlen(text), &M, err, sizeof err) != 0) {
    failures++;
    fprintf(stderr, "FAIL %s: a valid text was rejected: %s\n", what, err);
  }
}

static void in_memory_cases(void) {
  expect_ok("base", BASE);
  expect_ok("legs base", LEGS);
  expect_ok("driven base", DRIVEN);

  /* YAML syntax, with libyaml's line */
  expect_text("syntax: unclosed flow list", "name: t\nsimulation: [1, 2\nbodies: 3\n", 3, "yaml", "");
  expect_text("syntax: tab indentation", "name: t\n\tsimulation: 1\n", 2, "yaml", "tab");
  expect_text("syntax: bad UTF-8", "name: t\nsimulation: \xc3\x28\n", 2, "yaml", "UTF-8");
  expect_text("syntax: undefined alias", "name: t\nsimulation: *sim\n", 2, "yaml", "undefined alias");
  expect_text("empty file", "# nothing\n", 1, "(file)", "empty");
  expect_text("top level a list", "- a\n- b\n", 1, "(file)", "expected a mapping at the top level");
  {
    char *s = malloc(sizeof BASE + 32);
    strcpy(s, BASE);
    strcat(s, "---\nname: again\n");
    expect_text("second document", s, 11, "(file)", "a second YAML document");
    free(s);
  }

  /* unknown keys at every level, with suggestions */
  expect_sub("unknown top key", BASE, "name: t", "nmae: t", 1, "nmae", "unknown key (did you mean 'name'?)");
  expect_sub("unknown body key", BASE, "mass: 1.0", "mas: 1.0", 5, "bodies[0].mas", "did you mean 'mass'?");
  expect_sub("unknown joint key", BASE, "pos: [0.0, 0.0]}", "pos: [0.0, 0.0], posx: 1}", 9, "bodies[0].joint.posx",
             "unknown key (did you mean 'pos'?)");
  expect_sub("unknown sim key", BASE, "gravity:", "gravty:", 2, "simulation.gravty", "did you mean 'gravity'?");
  expect_sub("unknown key far off", BASE, "mass: 1.0", "zzzzzz: 1.0", 5, "bodies[0].zzzzzz", "unknown key");
  expect_sub("key of another joint type", BASE, "pos: [0.0, 0.0]}", "pos: [0.0, 0.0], k: 3}", 9,
             "bodies[0].joint.k", "not used by a pin joint");
  expect_sub("root joint with pos", BASE, "type: pin,", "type: root,", 9, "bodies[0].joint.pos",
             "not used by a root joint");
  expect_sub("unknown joint type", BASE, "type: pin,", "type: pinn,", 9, "bodies[0].joint.type",
             "did you mean 'pin'?");
  expect_sub("unknown leg key", LEGS, "  muscles:\n", "  muscle:\n", 29, "legs.muscle", "did you mean 'muscles'?");
  expect_sub("unknown balance key", DRIVEN, "kp_pitch:", "kp_pich:", 25, "controller.balance.kp_pich",
             "did you mean 'kp_pitch'?");
  expect_sub("duplicate key", BASE, "mass: 1.0\n", "mass: 1.0\n    mass: 2.0\n", 6, "bodies[0].mass",
             "duplicate key (first on line 5)");

  /* missing required values */
  expect_sub("missing izz", BASE, "    izz: 0.1\n", "", 4, "bodies[0].izz", "missing required value");
  expect_sub("empty mass", BASE, "mass: 1.0", "mass:", 5, "bodies[0].mass", "missing required value");
  expect_sub("missing simulation", BASE, "simulation: {", "simulation_x: {", 2, "simulation_x", "unknown key");
  expect_text("missing simulation section", "name: t\n" ROD, 1, "simulation", "missing required value");
  expect_text("missing name", HDR ROD + 8, 1, "name", "missing required value");
  expect_sub("missing parent", HDR ROD "  - name: b\n    mass: 1\n    izz: 1\n    length: 1\n    com: [0, 0]\n"
             "    joint: {name: j, type: driven, pos: [0, 0]}\n", "", "", 10, "bodies[1].parent",
             "missing required value");
  expect_sub("missing contact_law", LEGS, "contact_law:", "# contact_law:", 27, "contact_law",
             "missing required value");
  expect_sub("missing arms", LEGS, "      arms_cm: {knee: 4.5}\n", "", 30, "legs.muscles[0].arms_cm",
             "missing required value");

  /* numbers */
  expect_sub("not a number", BASE, "mass: 1.0", "mass: abc", 5, "bodies[0].mass", "'abc' is not a number");
  expect_sub("hex is not a number", BASE, "mass: 1.0", "mass: 0x10", 5, "bodies[0].mass", "is not a number");
  expect_sub("infinite", BASE, "mass: 1.0", "mass: 1e999", 5, "bodies[0].mass", "not a finite number");
  /* magnitudes no walker can mean (a unit typo): refused with the line, not
     met later as a non-finite state */
  expect_sub("an underflowing number", BASE, "mass: 1.0", "mass: 1e-400", 5, "bodies[0].mass",
             "'1e-400' is below the smallest normal double (2.22507e-308)");
  expect_sub("a denormal number", BASE, "mass: 1.0", "mass: 1e-310", 5, "bodies[0].mass",
             "'1e-310' is below the smallest normal double");
  expect_sub("a range message with the value as written", BASE, "mass: 1.0", "mass: 10000.01", 5,
             "bodies[0].mass", "must be in (0, 10000] (got 10000.01)");
  /* positions: a COM, a joint or a contact point within 100 m (a unit typo
     in mm is refused), the floor too */
  expect_sub("a COM in mm", BASE, "com: [0.0, -0.5]", "com: [0.0, -500]", 8, "bodies[0].com[1]",
             "must be in [-100, 100] (got -500)");
  expect_sub("a joint 1e200 m away", BASE, "pos: [0.0, 0.0]", "pos: [1e200, 0.0]", 9,
             "bodies[0].joint.pos[0]", "must be in [-100, 100]");
  /* ... and a body's points within twice its length of its frame origin (a
     slip of a decimal place that the 100 m range lets through) */
  expect_sub("a COM ten times too far", BASE, "com: [0.0, -0.5]", "com: [0.0, -5.0]", 8,
             "bodies[0].com", "lies 5 m from the frame origin of body 'rod', more than 2 x its "
             "length (1 m)");
  {
    char *t = subst(BASE, "com: [0.0, -0.5]", "com: [0.0, -2.0]"); /* on the limit */
    expect_ok("a COM at twice the length", t);
    free(t);
  }
  expect_sub("a knee ten times too far down the thigh", LEGS, "pos: [0.0, -0.4], k: 0",
             "pos: [0.0, -4.0], k: 0", 25, "legs.bodies[1].joint.pos",
             "lies 4 m from the frame origin of body 'r_thigh', more than 2 x its length (0.4");
  expect_sub("a toe off its foot", LEGS, "{name: toe, body: shank, pos: [0.1, -0.4]}",
             "{name: toe, body: shank, pos: [1.0, -0.4]}", 28, "legs.contacts[1].pos",
             "lies 1.077 m from the frame origin of body 'r_shank'");
  expect_sub("a contact point in mm", LEGS, "{name: toe, body: shank, pos: [0.1, -0.4]}",
             "{name: toe, body: shank, pos: [100.5, -0.4]}", 28, "legs.contacts[1].pos[0]",
             "must be in [-100, 100]");
  expect_sub("the floor 1e12 m up", LEGS, "floor_y: 0}", "floor_y: 1e12}", 36,
             "contact_law.floor_y", "must be in [-100, 100]");
  expect_sub("a moment arm of 3 km", LEGS, "arms_cm: {knee: 4.5}", "arms_cm: {knee: 3e5}", 32,
             "legs.muscles[0].arms_cm.knee", "must be in [-100, 100] (got 300000)");
  /* a settling run needs its two 10 Hz samples */
  expect_sub("settle 0.05 s", BASE, "gravity: 9.81}", "gravity: 9.81, settle: 0.05}", 2,
             "simulation.settle", "0 (no settling) or at least 0.1 s");
  {
    /* optional flags written empty take their default, as absent ones do */
    char *t = subst(BASE, "pos: [0.0, 0.0]}", "pos: [0.0, 0.0], driven: ~}");
    expect_ok("driven: ~", t);
    free(t);
  }
  expect_sub("mass of 1e308 kg", BASE, "mass: 1.0", "mass: 1e308", 5, "bodies[0].mass",
             "must be in (0, 10000] (got 1e+308)");
  expect_sub("izz of 1e6", BASE, "izz: 0.1", "izz: 1e6", 6, "bodies[0].izz", "must be in (0, 10000]");
  expect_sub("yaml .inf", BASE, "mass: 1.0", "mass: .inf", 5, "bodies[0].mass", "is not a number");
  expect_sub("yaml .nan", BASE, "izz: 0.1", "izz: .nan", 6, "bodies[0].izz", "is not a number");
  expect_sub("quoted number", BASE, "mass: 1.0", "mass: \"1.0\"", 5, "bodies[0].mass", "quoted string");
  /* an explicit tag: !!str is a string (libyaml gives it a plain scalar's tag),
     a custom tag is not a number either; after an anchor too */
  expect_sub("!!str number", BASE, "mass: 1.0", "mass: !!str 1.0", 5, "bodies[0].mass",
             "tagged value");
  expect_sub("custom-tag number", BASE, "mass: 1.0", "mass: !custom 1.0", 5, "bodies[0].mass",
             "tagged value");
  expect_sub("anchored tagged number", BASE, "mass: 1.0", "mass: &m !!float 1.0", 5,
             "bodies[0].mass", "tagged value");
  /* after a line with multi-byte characters (libyaml's marks count characters) */
  expect_sub("tagged number after UTF-8", BASE, "mass: 1.0\n    izz: 0.1",
             "mass: 1.0  # \xc3\xa9\xe2\x80\x94\xe2\x80\x94\n    izz: !!str 0.1", 6, "bodies[0].izz",
             "tagged value");
  /* just above a limit: the digits that make it so */
  expect_sub("mass a hair over 10000", BASE, "mass: 1.0", "mass: 10000.000000000002", 5,
             "bodies[0].mass", "must be in (0, 10000] (got 10000.000000000002)");
  expect_sub("list as number", BASE, "mass: 1.0", "mass: [1.0]", 5, "bodies[0].mass", "got a list");
  expect_sub("com of one number", BASE, "com: [0.0, -0.5]", "com: [0.0]", 8, "bodies[0].com", "two numbers");
  expect_sub("com not numeric", BASE, "com: [0.0, -0.5]", "com: [0.0, x]", 8, "bodies[0].com[1]", "not a number");

  /* positive quantities */
  expect_sub("negative mass", BASE, "mass: 1.0", "mass: -1.0", 5, "bodies[0].mass",
             "must be in (0, 10000] (got -1)");
  expect_sub("zero mass", BASE, "mass: 1.0", "mass: 0", 5, "bodies[0].mass", "must be in (0, 10000] (got 0)");
  expect_sub("zero inertia", BASE, "izz: 0.1", "izz: 0.0", 6, "bodies[0].izz", "must be in (0, 10000]");
  expect_sub("negative length", BASE, "length: 1.0", "length: -2", 7, "bodies[0].length", "must be in (0, 100]");
  expect_sub("zero pcsa", LEGS, "pcsa_cm2: 200", "pcsa_cm2: 0", 31, "legs.muscles[0].pcsa_cm2", "must be > 0");
  expect_sub("negative fmax", LEGS, "pcsa_cm2: 200\n", "pcsa_cm2: 200\n      fmax: -5\n", 32, "legs.muscles[0].fmax",
             "must be > 0");
  expect_sub("duplicate key in a flow mapping", LEGS, "rest: 0}\n    - name: shank", "rest: 0, k: -1}\n    - name: shank", 18,
             "legs.bodies[0].joint.k", "duplicate key");
  expect_sub("negative spring k", LEGS, "k: 0, c: 0, rest: 0}\n    - name: shank",
             "k: -1, c: 0, rest: 0}\n    - name: shank", 18, "legs.bodies[0].joint.k", "must be >= 0");

  /* ranges */
  expect_sub("negative friction", LEGS, "mu: 0.5", "mu: -0.1", 36, "contact_law.mu", "must be >= 0");
  expect_sub("zero exponent", LEGS, "e: 1.5", "e: 0", 36, "contact_law.e", "must be > 0");
  expect_sub("zero dmax", LEGS, "dmax: 0.001", "dmax: 0", 36, "contact_law.dmax", "must be > 0");
  expect_sub("zero v_slip", LEGS, "v_slip: 0.1", "v_slip: 0", 36, "contact_law.v_slip", "must be > 0");
  expect_sub("negative cmax", LEGS, "cmax: 100", "cmax: -1", 36, "contact_law.cmax", "must be >= 0");
  expect_sub("zero rtol", BASE, "rtol: 1.0e-6", "rtol: 0", 2, "simulation.rtol", "must be in (0, 1)");
  expect_sub("negative atol", BASE, "atol: 1.0e-8", "atol: -1e-8", 2, "simulation.atol", "must be > 0");
  expect_sub("zero t_end", BASE, "t_end: 1.0", "t_end: 0", 2, "simulation.t_end", "must be > 0");
  expect_sub("t_end too long", BASE, "t_end: 1.0", "t_end: 1.0e5", 2, "simulation.t_end",
             "1e+07 samples, more than the 1e+06 a run keeps");
  expect_sub("settle too long", BASE, "gravity: 9.81", "gravity: 9.81, settle: 2.0e5", 2,
             "simulation.settle", "at the settling run's 10 Hz is 2e+06 samples");
  expect_sub("out_rate too high", BASE, "out_rate: 100", "out_rate: 2e6", 2, "simulation.t_end",
             "2e+06 samples");
  expect_sub("zero gravity", BASE, "gravity: 9.81", "gravity: 0", 2, "simulation.gravity", "must be in (0, 100]");
  expect_sub("zero period", DRIVEN, "period: 2.0", "period: 0", 11, "trajectories.period",
             "must be in [0.01, 1000]");
  expect_sub("period of 1e-300 s", DRIVEN, "period: 2.0", "period: 1e-300", 11,
             "trajectories.period", "must be in [0.01, 1000] (got 1e-300)");
  expect_sub("left_phase 1", DRIVEN, "period: 2.0", "period: 2.0\n  left_phase: 1.0", 12, "trajectories.left_phase",
             "must be in [0, 1)");
  expect_sub("sign 2", DRIVEN, "sign: 1", "sign: 2", 14, "trajectories.joints.pin.sign", "must be 1 or -1");
  expect_sub("theta1_nom range", DRIVEN, "theta1_nom: 0.0", "theta1_nom: 4", 29, "controller.balance.theta1_nom",
             "must be in [-3.14159, 3.14159]");
  expect_sub("negative kp", DRIVEN, "kp: 1000", "kp: -1", 21, "controller.joints.pin.kp", "must be >= 0");
  expect_sub("bool", DRIVEN, "enabled: true", "enabled: yes", 23, "controller.balance.enabled",
             "expected true or false, got 'yes'");

  /* names */
  expect_sub("model name not an identifier", BASE, "name: t", "name: 9t", 1, "name", "is not a name");
  expect_sub("model name with a dash", BASE, "name: t", "name: flexible-ankle", 1, "name", "is not a name");
  expect_sub("body name too long", BASE, "name: rod", "name: r0123456789012345678901234567890123456789012345678", 4,
             "bodies[0].name", "longer than 47 characters");

  /* structure: parents, roots, duplicates, limits */
  expect_text("unknown parent", HDR ROD BODY("b", "rdo", "j"), 11, "bodies[1].parent",
              "unknown parent 'rdo' (did you mean 'rod'?)");
  expect_text("cyclic parent", HDR ROD BODY("a", "b", "ja") BODY("b", "a", "jb"), 11, "bodies[1].parent",
              "cyclic parent: body 'a' is its own ancestor");
  expect_text("self parent", HDR ROD BODY("a", "a", "ja"), 11, "bodies[1].parent", "cyclic parent");
  expect_text("no root", HDR "bodies:\n" BODY("a", "b", "ja") BODY("b", "a", "jb"), 4, "bodies", "no root");
  expect_text("two roots", HDR ROD
              "  - name: rod2\n    mass: 1\n    izz: 1\n    length: 1\n    com: [0, 0]\n"
              "    joint: {name: pin2, type: pin, pos: [1, 0]}\n", 15, "bodies[1].joint.type", "a second root");
  expect_sub("root with a parent", BASE, "    mass: 1.0\n", "    parent: rod\n    mass: 1.0\n", 5, "bodies[0].parent",
             "has no parent");
  expect_text("duplicate body name", HDR ROD BODY("rod", "rod", "j"), 10, "bodies[1].name",
              "duplicate body name 'rod' (first on line 4)");
  expect_text("duplicate joint name", HDR ROD BODY("b", "rod", "pin"), 16, "bodies[1].joint.name",
              "duplicate joint name 'pin' (first on line 9)");
  {
    char *s = subst(LEGS, "legs:\n", BODY("r_thigh", "pelvis", "other") "legs:\n");
    expect_text("leg copy collides with a body", s, 19, "legs.bodies[0].name", "duplicate body name 'r_thigh'");
    free(s);
  }
  expect_sub("duplicate contact", LEGS, "{name: toe,", "{name: heel,", 28, "legs.contacts[1].name",
             "duplicate contact name 'r_heel' (first on line 27)");
  expect_sub("duplicate muscle", LEGS, "name: gluteus", "name: vasti", 33, "legs.muscles[1].name",
             "duplicate muscle name 'r_vasti'");
  expect_sub("contact on unknown body", LEGS, "{name: heel, body: shank", "{name: heel, body: shin", 27,
             "legs.contacts[0].body", "unknown body 'shin'");
  expect_sub("muscle on unknown joint", LEGS, "arms_cm: {knee: 4.5}", "arms_cm: {ankle: 4.5}", 32,
             "legs.muscles[0].arms_cm.ankle", "unknown joint 'ankle'");
  /* inside legs, another leg's name by its side (the left leg hung from the right thigh) */
  expect_sub("legs parent with a side", LEGS, "      parent: thigh\n", "      parent: r_thigh\n", 20,
             "legs.bodies[1].parent", "'r_thigh' inside legs is a leg body with its side");
  expect_sub("legs contact body with a side", LEGS, "name: heel, body: shank",
             "name: heel, body: l_shank", 27, "legs.contacts[0].body", "with its side");
  expect_sub("legs muscle joint with a side", LEGS, "arms_cm: {knee: 4.5}",
             "arms_cm: {r_knee: 4.5}", 32, "legs.muscles[0].arms_cm.r_knee",
             "a leg joint with its side");
  /* names the generated code's upper-case macros could not tell apart */
  expect_sub("joint names differing in case", LEGS, "{name: knee, type: passive",
             "{name: HIP, type: passive", 25, "legs.bodies[1].joint.name", "only in case");
  expect_sub("contact names differing in case", LEGS, "name: toe, body", "name: HEEL, body", 28,
             "legs.contacts[1].name", "only in case");
  expect_text("joint named as a root coordinate",
              HDR "bodies:\n"
                  "  - name: pelvis\n    mass: 1.0\n    izz: 0.1\n    length: 0.1\n"
                  "    com: [0.0, 0.05]\n    joint: {name: root, type: root}\n" BODY("arm", "pelvis", "pitch"),
              16, "bodies[1].joint.name", "taken by the free root's coordinates");
  /* read, then refused by the muscle solver without the file's line before */
  expect_sub("muscle with every arm 0", LEGS, "arms_cm: {knee: 4.5}", "arms_cm: {knee: 0.0}", 32,
             "legs.muscles[0].arms_cm", "every moment arm is 0");
  expect_sub("muscle crossing a weld", LEGS, "name: knee, type: passive, pos: [0.0, -0.4], k: 0, c: 0, rest: 0",
             "name: knee, type: weld, pos: [0.0, -0.4], angle: 0", 32, "legs.muscles[0].arms_cm.knee",
             "is a weld joint: a muscle crosses only driven, passive or pin joints");
  expect_sub("leg body as root", LEGS, "name: knee, type: passive, pos: [0.0, -0.4], k: 0, c: 0, rest: 0",
             "name: knee, type: pin, pos: [0.0, -0.4]", 25, "legs.bodies[1].joint.type", "cannot be the root");
  {
    /* 33 bodies: the 33rd (bodies[32]) is one too many */
    char *s = malloc(64 * 1024), item[256];
    strcpy(s, HDR ROD);
    for (int i = 1; i <= 32; i++) {
      snprintf(item, sizeof item, BODY("b%d", "%s", "j%d"), i, i == 1 ? "rod" : "", i);
      if (i > 1) snprintf(item, sizeof item, BODY("b%d", "b%d", "j%d"), i, i - 1, i);
      strcat(s, item);
    }
    expect_text("too many bodies", s, 10 + 7 * 31, "bodies[32]", "too many bodies: at most 32");
    free(s);
  }
  {
    /* 16 leg bodies: root + 2 x 16 = 33 fails on the left copy of the last */
    char *s = malloc(64 * 1024), item[320];
    strcpy(s, HDR "bodies:\n  - {name: p, mass: 1, izz: 1, length: 1, com: [0, 0], joint: {name: root, type: root}}\n"
              "legs:\n  bodies:\n");
    for (int i = 0; i < 16; i++) {
      snprintf(item, sizeof item, "    - {name: s%d, parent: %s%d, mass: 1, izz: 1, length: 1, com: [0, 0], "
               "joint: {name: j%d, type: passive, pos: [0, 0], k: 0, c: 0, rest: 0}}\n",
               i, i == 0 ? "p" : "s", i == 0 ? 0 : i - 1, i);
      if (i == 0) snprintf(item, sizeof item, "    - {name: s0, parent: p, mass: 1, izz: 1, length: 1, com: [0, 0], "
                          "joint: {name: j0, type: passive, pos: [0, 0], k: 0, c: 0, rest: 0}}\n");
      strcat(s, item);
    }
    expect_text("too many bodies with legs", s, 22, "legs.bodies[15]", "counting both legs");
    free(s);
  }

  /* trajectories and controller */
  {
    /* an optional key written empty (~) takes its default, as when absent */
    char *t = subst(DRIVEN, "  period: 2.0\n", "  period: 2.0\n  left_phase: ~\n");
    expect_ok("left_phase: ~", t);
    checks++;
    if (M.sim.left_phase != 0.5) {
      failures++;
      fprintf(stderr, "FAIL left_phase: ~ read as %g, not the default 0.5\n", M.sim.left_phase);
    }
    free(t);
  }
  expect_sub("out_rate not dividing t_end", BASE, "out_rate: 100", "out_rate: 2.5", 2,
             "simulation.out_rate", "2.5 sample intervals: it must divide t_end");
  expect_sub("one sample", BASE, "out_rate: 100", "out_rate: 0.5", 2, "simulation.out_rate",
             "fewer than the 2 samples");
  expect_sub("c0 in degrees", DRIVEN, "c0: 0.0", "c0: 21.35", 16, "trajectories.joints.pin.c0",
             "must be in [-3.14159, 3.14159] (got 21.35)");
  expect_sub("a harmonic in degrees", DRIVEN, "a: [0.0]", "a: [30.0]", 17,
             "trajectories.joints.pin.a[0]", "must be in [-3.14159, 3.14159] (got 30)");
  expect_sub("pitch_sign 0", DRIVEN, "enabled: true\n", "enabled: true\n    pitch_sign: 0\n", 24,
             "controller.balance.pitch_sign", "must be 1 or -1 (got 0)");
  expect_sub("min_swing 0", DRIVEN, "enabled: true\n", "enabled: true\n    min_swing: 0\n", 24,
             "controller.balance.min_swing", "must be in (0, 0.5] (got 0)");
  expect_sub("a legs body named with a side", LEGS, "    - name: shank\n", "    - name: r_shank\n",
             19, "legs.bodies[1].name", "'r_shank' inside legs: the reader gives each leg its side");
  {
    /* a legs name of the longest length allowed keeps its last character */
    char *a = subst(LEGS, "    - name: shank\n",
                    "    - name: ssssssssssssssssssssssssssssssssssssssssssssA\n");
    char *b = subst(a, "body: shank", "body: ssssssssssssssssssssssssssssssssssssssssssssA");
    char *c = subst(b, "body: shank", "body: ssssssssssssssssssssssssssssssssssssssssssssA");
    char e[512] = "";
    const int rc = gm_model_load_mem("long.yaml", c, strlen(c), &M, e, sizeof e);
    checks++;
    if (rc != 0 || gm_model_body(&M, "r_ssssssssssssssssssssssssssssssssssssssssssssA") < 0) {
      failures++;
      fprintf(stderr, "FAIL a 45-character legs name: %s\n", rc ? e : "cut short");
    }
    free(a);
    free(b);
    free(c);
  }
  {
    /* a driven leg's hip given a trajectory by one side's name */
    char *a = subst(LEGS, "{name: hip, type: passive, pos: [0.0, 0.0], k: 0, c: 0, rest: 0}",
                    "{name: hip, type: driven, pos: [0.0, 0.0]}");
    char *b = malloc(strlen(a) + 200);
    strcpy(b, a);
    strcat(b, "trajectories:\n  period: 1.0\n  joints:\n"
              "    r_hip: {sign: 1, offset: 0, c0: 0, a: [0], b: [0]}\n");
    expect_text("a leg joint's trajectory by one side's name", b, 40, "trajectories.joints.r_hip",
                "one leg's copy of a legs joint: its trajectory is given once, for both legs, as "
                "'hip'");
    free(a);
    free(b);
  }
  expect_sub("trajectory on an undriven pin", DRIVEN, "driven: true}", "driven: false}", 13,
             "trajectories.joints.pin", "only driven joints follow a trajectory");
  expect_sub("trajectory on an unknown joint", DRIVEN, "    pin:\n      sign", "    pn:\n      sign", 13,
             "trajectories.joints.pn", "unknown joint 'pn' (did you mean 'pin'?)");
  expect_sub("driven joint without trajectory", BASE, "pos: [0.0, 0.0]}", "pos: [0.0, 0.0], driven: true}", 4,
             "trajectories", "driven joint 'pin' needs a trajectory");
  expect_sub("a and b differ", DRIVEN, "a: [0.0]", "a: [0.0, 0.1]", 18, "trajectories.joints.pin.b",
             "has 1 coefficients but a has 2");
  expect_sub("too many harmonics", DRIVEN, "a: [0.0]", "a: [0, 0, 0, 0, 0, 0, 0, 0, 0]", 17,
             "trajectories.joints.pin.a", "expected 1 to 8 coefficients");
  expect_sub("gains without trajectory", DRIVEN, "    pin: {kp", "    pn: {kp", 21, "controller.joints.pn",
             "no trajectory for joint 'pn'");
  expect_sub("missing gains", DRIVEN, "  joints:\n    pin: {kp: 1000, kd: 10}\n", "  joints: {}\n", 20,
             "controller.joints.pin", "missing required value");
  expect_sub("missing kd", DRIVEN, "{kp: 1000, kd: 10}", "{kp: 1000}", 21, "controller.joints.pin.kd",
             "missing required value");
  {
    char *s = subst(DRIVEN, "controller:\n", "controller_:\n");
    expect_text("unknown controller spelling", s, 19, "controller_", "did you mean 'controller'?");
    free(s);
  }
  {
    const char *cut = strstr(DRIVEN, "controller:");
    char *s = malloc(sizeof DRIVEN);
    memcpy(s, DRIVEN, (size_t)(cut - DRIVEN));
    s[cut - DRIVEN] = 0;
    expect_text("missing controller", s, 13, "controller", "missing required value");
    free(s);
  }
}

/* The message buffer is never overrun and always terminated. */
static void small_buffers(void) {
  char err[8];
  memset(err, 'x', sizeof err);
  const char *bad = "name: [";
  checks++;
  int rc = gm_model_load_mem("case.yaml", bad, strlen(bad), &M, err, sizeof err);
  if (rc == 0 || memchr(err, 0, sizeof err) == NULL) {
    failures++;
    fprintf(stderr, "FAIL small buffer\n");
  }
  checks++;
  if (gm_model_load_mem("case.yaml", bad, strlen(bad), &M, NULL, 0) == 0) {
    failures++;
    fprintf(stderr, "FAIL NULL buffer accepted a bad file\n");
  }
  char e2[512];
  checks++;
  rc = gm_model_load("/nonexistent/none.yaml", &M, e2, sizeof e2);
  if (rc == 0 || strncmp(e2, "/nonexistent/none.yaml:0: (file): cannot read", 45) != 0) {
    failures++;
    fprintf(stderr, "FAIL missing file: %s\n", e2);
  }
  /* not a regular file (a device is read without end, a FIFO blocks) */
  rc = gm_model_load("/dev/null", &M, e2, sizeof e2);
  check_msg("a device as the model", rc, e2, "/dev/null", 0, "(file)", "not a regular file");
  /* larger than 4 MB: refused before it is read */
  {
    char big[] = "/tmp/gait-model-big-XXXXXX";
    const int fd = mkstemp(big);
    const int made = fd >= 0 && ftruncate(fd, (off_t)GM_MAX_FILE + 1) == 0;
    if (fd >= 0)
      close(fd);
    checks++;
    if (!made) {
      failures++;
      fprintf(stderr, "FAIL cannot make %s\n", big);
    } else {
      rc = gm_model_load(big, &M, e2, sizeof e2);
      check_msg("a 4 MB + 1 model file", rc, e2, big, 0, "(file)", "larger than the 4 MB");
    }
    unlink(big);
  }
  /* [ and { nested deeper than GM_MAX_NESTING: refused at the line before
     libyaml's parse (whose time grows with the square of the depth) */
  {
    const int n = 100000;
    char *t = malloc((size_t)2 * n + 64);
    if (t) {
      int k = sprintf(t, "name: x\njunk: ");
      for (int i = 0; i < n; i++)
        t[k++] = '[';
      for (int i = 0; i < n; i++)
        t[k++] = ']';
      strcpy(t + k, "\n");
      expect_text("[ nested 100 000 deep", t, 2, "yaml", "nested more than 64 deep");
      /* 64 levels are read (and refused only for the unknown key) */
      k = sprintf(t, "name: x\njunk: ");
      for (int i = 0; i < 64; i++)
        t[k++] = '[';
      for (int i = 0; i < 64; i++)
        t[k++] = ']';
      strcpy(t + k, "\n");
      char e3[512] = "";
      rc = gm_model_load_mem("case.yaml", t, strlen(t), &M, e3, sizeof e3);
      checks++;
      if (rc == 0 || strstr(e3, "nested")) {
        failures++;
        fprintf(stderr, "FAIL 64 levels: %s\n", e3);
      }
      free(t);
    }
  }
}

/* Every .yaml file in tests/models/bad/: first line "# expect: LINE: FIELD: text". */
static void bad_files(const char *src) {
  char dir[1024];
  snprintf(dir, sizeof dir, "%s/tests/models/bad", src);
  DIR *d = opendir(dir);
  int n = 0;
  if (!d) {
    failures++;
    fprintf(stderr, "FAIL cannot open %s\n", dir);
    return;
  }
  struct dirent *e;
  while ((e = readdir(d))) {
    size_t l = strlen(e->d_name);
    if (l < 6 || strcmp(e->d_name + l - 5, ".yaml") != 0) continue;
    char path[2048], err[512] = "";
    snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
    size_t len;
    char *text = gu_read_file(path, &len);
    int line = 0;
    char field[256] = "", msg[256] = "";
    if (!text || sscanf(text, "# expect: %d: %255[^:]: %255[^\n]", &line, field, msg) != 3) {
      failures++;
      fprintf(stderr, "FAIL %s: no '# expect: LINE: FIELD: text' first line\n", path);
      free(text);
      continue;
    }
    free(text);
    int rc = gm_model_load(path, &M, err, sizeof err);
    check_msg(e->d_name, rc, err, path, line, field, msg);
    n++;
  }
  closedir(d);
  checks++;
  if (n < 5) {
    failures++;
    fprintf(stderr, "FAIL only %d bad files found in %s\n", n, dir);
  }
}

/* Every prefix of a real model either loads or fails with "FILE:N: ...". */
static void prefixes(const char *src) {
  char path[1024], err[512];
  snprintf(path, sizeof path, "%s/models/normal.yaml", src);
  size_t len;
  char *text = gu_read_file(path, &len);
  checks++;
  if (!text) {
    failures++;
    fprintf(stderr, "FAIL cannot read %s\n", path);
    return;
  }
  int bad = 0;
  for (size_t n = 0; n < len; n += 7) {
    err[0] = 0;
    int rc = gm_model_load_mem("prefix.yaml", text, n, &M, err, sizeof err);
    int line;
    char colon;
    if (rc != 0 && (sscanf(err, "prefix.yaml:%d%c", &line, &colon) != 2 || colon != ':' ||
                    strchr(err, '\n') || line < 0)) {
      if (bad++ < 5) fprintf(stderr, "FAIL prefix %zu: malformed message '%s'\n", n, err);
    }
  }
  if (gm_model_load_mem("prefix.yaml", text, len, &M, err, sizeof err) != 0) {
    bad++;
    fprintf(stderr, "FAIL whole file: %s\n", err);
  }
  if (bad) failures++;
  free(text);
}

int main(int argc, char **argv) {
  if (argc != 2) {
    fprintf(stderr, "usage: test_model_errors SOURCE_DIR\n");
    return 2;
  }
  in_memory_cases();
  small_buffers();
  bad_files(argv[1]);
  prefixes(argv[1]);
  printf("test_model_errors: %d checks, %d failures\n", checks, failures);
  return failures ? 1 : 0;
}
