# flexible-ankle.yaml — the thesis's first below-knee prosthesis model
# (thesis 4.1.5.1): both ankles are passive torsional spring-dampers instead of
# driven joints, and the muscles crossing the ankle (gastroc, soleus, tibialis
# anterior) are removed.  9 coordinates: free trunk (3), hips and knees
# (driven), ankles (passive).
#
# Format and every key: docs/model-format.md.  Units are SI (m, kg, kg m^2, rad,
# s, N) unless the key name says otherwise (pcsa_cm2, arms_cm).
#
# Coordinates (generator/gm_model.h): x forward, y up, angles counter-clockwise
# positive seen from the walker's right.  hip + = flexion, knee + = EXTENSION,
# ankle + = dorsiflexion.
#
# Sources: see models/normal.yaml, whose comments explain every shared number.
# This file repeats every number of normal.yaml except the ankle (and the
# settling time); the controller's values are the three walkers' common set
# (docs/model-notes.md, eighth attempt); tests/test_model_shipped.c checks
# that the rest agrees.

name: flexible_ankle

simulation:
  t_end: 10.0        # s; thesis 7.4: simulations of "approximately 10 seconds"
  rtol: 1.0e-5       # thesis Table A.1 integrator tolerance 1.0E-5
  atol: 1.0e-6       # assumption: absolute floor one decade under rtol (angles ~1 rad, lengths ~1 m)
  out_rate: 100.0    # Hz; thesis Table A.1 time step 0.01 s
  gravity: 9.81      # m/s^2; thesis 3.1.2
  settle: 10.0       # s; the recorded run starts on this walker's limit cycle after 10 s of walking from the pattern start (docs/model-notes.md, seventh attempt: from the pattern start, at the normal walker's speed, the first strides reach 2-3 body weights)

# ---------------------------------------------------------------------------
# Bodies that are not part of a leg.  The five upper-body segments of thesis
# Table 4.2 are stacked upward from the hip joint centre and welded together
# (thesis 4.3.1: "connected with rigid joints"); the generator lumps them into
# one trunk body.  The thesis does not place them: the stacking order (lower
# torso at the hips, then central torso, torso, neck, head, each segment's
# proximal end at the previous one's distal end) is an assumption, and so is
# each COM at mid-length (Winter Table 4.1 has no rows for these pieces).
# Check: the lumped COM lies 0.307 m above the hips; Winter's HAT COM is
# 0.626 x GTR-to-shoulder (data/anthropometry_winter_table4_1.csv) =
# 0.626 x 0.517 m = 0.324 m with these lengths — 3 % of the HAT length apart.
# Masses, Izz (about the COM) and lengths: thesis Table 4.2 (mm -> m).
bodies:
  - name: lower_torso             # root: its frame origin is the hip joint centre
    mass: 8.63
    izz: 6.77e-2
    length: 0.092
    com: [0.0, 0.046]             # assumption: mid-length
    joint: {name: root, type: root}

  - name: central_torso
    parent: lower_torso
    mass: 7.47
    izz: 4.94e-2
    length: 0.077
    com: [0.0, 0.0385]            # assumption: mid-length
    joint: {name: lumbar, type: weld, pos: [0.0, 0.092], angle: 0.0}

  - name: torso                   # thesis: "Torso (including arms)"
    parent: central_torso
    mass: 21.63
    izz: 1.74e-1
    length: 0.348
    com: [0.0, 0.174]             # assumption: mid-length
    joint: {name: thoracic, type: weld, pos: [0.0, 0.077], angle: 0.0}

  - name: neck
    parent: torso
    mass: 1.30
    izz: 2.61e-3
    length: 0.145
    com: [0.0, 0.0725]            # assumption: mid-length
    joint: {name: cervical, type: weld, pos: [0.0, 0.348], angle: 0.0}

  - name: head
    parent: neck
    mass: 5.03
    izz: 2.70e-2
    length: 0.256
    com: [0.0, 0.128]             # assumption: mid-length
    joint: {name: atlas, type: weld, pos: [0.0, 0.145], angle: 0.0}

# ---------------------------------------------------------------------------
# One leg, written once.  The reader makes a right leg (prefix r_, side +1) and
# a left leg (prefix l_, side -1) from it: bodies r_thigh ..., joints r_hip ...,
# contacts r_heel ..., muscles r_soleus ...  Names inside this section (parent,
# contact body, muscle joints) refer to the same side's copy.
legs:
  bodies:
    - name: thigh                 # thesis "Upper Leg"
      parent: lower_torso
      mass: 7.88
      izz: 1.49e-1
      length: 0.440
      com: [0.0, -0.19052]        # 0.433 x 0.440 below the hip: Winter Table 4.1 thigh COM_from_proximal (data/anthropometry_winter_table4_1.csv)
      joint: {name: hip, type: driven, pos: [0.0, 0.0]}   # both hips at the root origin

    - name: shank                 # thesis "Lower Leg"
      parent: thigh
      mass: 3.54
      izz: 3.96e-2
      length: 0.376
      com: [0.0, -0.162808]       # 0.433 x 0.376 below the knee: Winter Table 4.1 "Leg" COM_from_proximal
      joint: {name: knee, type: driven, pos: [0.0, -0.440]}   # thigh length below the hip

    - name: foot
      parent: shank
      mass: 2.05
      izz: 8.53e-3
      length: 0.220               # heel to toe (thesis Table 4.2)
      # Winter's foot COM is 0.5 of ankle -> 2nd metatarsal head; assumption:
      # the A-scaled toe point stands in for the metatarsal head, so the COM is
      # the midpoint of ankle and toe point: 0.5 x (0.1571, -0.0733).
      com: [0.07855, -0.03665]
      # Passive prosthetic ankle, thesis 4.1.5.1.  The thesis sets the initial
      # stiffness to the normal model's peak ankle torque / peak ankle deflection
      # and then optimises it.  From the normal walker (models/normal.yaml, fifth
      # attempt; `bench_sim_probe models/normal.yaml`, 100 Hz samples over
      # 3-10 s): peak |ankle torque| 119.5 N m over the ankle's range
      # -0.2793 .. 0.2866 rad = 0.5660 rad: k = 211.1 N m/rad.  (Until the fifth
      # attempt: Winter's peak plantarflexor moment 89.8 N m over his stride
      # ankle range 27.4 deg = 0.47822 rad, 187.8 N m/rad.)
      joint:
        name: ankle
        type: passive
        pos: [0.0, -0.376]        # shank length below the knee
        # The rule's 211.1 N m/rad (rest 0.12) does not walk with any controller
        # values tried (docs/model-notes.md, sixth and seventh attempts); the
        # shipped stiffness and rest angle were tuned with this walker's
        # controller values (seventh attempt) and kept with the common ones
        # (eighth attempt: 211.1 still falls, at 1.2 s).  The optimiser varies
        # all three.
        k: 818.8                  # N m/rad; tuned for this walker (the rule above: 211.1)
        # assumption: damping ratio 0.1 for the foot swinging about the ankle at
        # the rule's stiffness, c = 2 x 0.1 x sqrt(k I), I = Izz + m |com|^2 =
        # 0.02396 kg m^2, k = 211.1 (ratio 0.05 at the shipped k).
        c: 0.450                  # N m s/rad
        rest: 0.1433              # rad; tuned for this walker (0.12 until the seventh attempt: the shipped pattern's ankle angle averaged over its flat-foot phase 0.09-0.365)

  contacts:                       # data/foot_contact_points.csv, row A_gait2d_scaled_to_0.22m
    - {name: heel, body: foot, pos: [-0.0629, -0.0733]}
    - {name: toe,  body: foot, pos: [ 0.1571, -0.0733]}

  # Muscle groups of thesis Table 5.1.
  #   pcsa_cm2: data/muscle_strength_9groups.csv PCSAequiv_cm2 (= Fmax / 25 N/cm^2)
  #   fmax:     the same file, Fmax_gait10dof18musc_N (N)
  #   arms_cm:  moment arm in cm about each joint crossed, MODEL convention:
  #             + force gives + torque on that joint's coordinate.
  # Table 5.1 prints its signs in the thesis's joint convention, which is
  # clockwise-positive seen from the right at every joint: hip + = extension,
  # knee + = flexion, ankle + = plantarflexion.  (Its signs say so: gluteus
  # +10 hip is an extensor, vasti -4.5 knee an extensor, soleus +6.0 ankle a
  # plantarflexor, tibialis anterior -4.5 ankle a dorsiflexor.)  The model
  # convention is counter-clockwise-positive at every joint, so each value
  # below is the printed value negated; the printed value is in the comment.
  # Joints with a printed 0.0 are not crossed and are left out.
  muscles:
    - name: rectus_femoris
      pcsa_cm2: 46.76
      fmax: 1169
      arms_cm: {hip: 4.0, knee: 4.5}      # Table 5.1: hip -4.0, knee -4.5
    - name: biceps_femoris_long           # the two-joint hamstrings group (data README)
      pcsa_cm2: 108.00
      fmax: 2700
      arms_cm: {hip: -9.0, knee: -4.5}    # Table 5.1: hip 9.0, knee 4.5
    - name: vasti
      pcsa_cm2: 200.00
      fmax: 5000
      arms_cm: {knee: 4.5}                # Table 5.1: knee -4.5
    - name: biceps_femoris_short          # thesis "Biceps femoris"
      pcsa_cm2: 32.16
      fmax: 804
      arms_cm: {knee: -4.5}               # Table 5.1: knee 4.5
    - name: iliacus                       # iliopsoas group
      pcsa_cm2: 93.68
      fmax: 2342
      arms_cm: {hip: 2.5}                 # Table 5.1: hip -2.5
    - name: gluteus                       # gluteus maximus
      pcsa_cm2: 77.76
      fmax: 1944
      arms_cm: {hip: -10.0}               # Table 5.1: hip 10.0

# ---------------------------------------------------------------------------
# Foot-floor contact, thesis Eq. 4.1-4.2 and Table 4.1.  F = k y^e + STEP(y, 0,
# 0, dmax, cmax) ydot, friction mu N smoothed over v_slip.
contact_law:
  # k: Table 4.1 prints "2.0^6 N/m" (read as 2.0e6).  Two readings:
  #  (a) SI as printed: k = 2.0e6 N/m^e.  Body weight (71.0 kg, 697 N) on two
  #      points of one foot sinks each point (348/2.0e6)^(1/2.2) = 0.020 m —
  #      20 times dmax, implausible for a shoe on a hard floor.
  #  (b) ADAMS's default millimetre units, k = 2000 N/mm^e converted to SI as if
  #      e were 1 (x1000): the SI value is 2000 x 1000^2.2 = 7.96e9 N/m^e,
  #      which sinks 0.45 mm, of the order of dmax = 1 mm.
  # Neither works with position-servoed legs (docs/model-notes.md): (a) sinks
  # 2 cm and the swing toe catches the floor; (b) gives rigid impacts of 10-20
  # body weights.  The thesis tuned its contact constants to Winter's force
  # plate data, so k is a tuned parameter here too: 4.0e7 sinks one loaded
  # point 5 mm, between the two readings.
  k: 1.0e7           # N/m^e; tuned (printed 2.0e6, see above); 4.0e7 until the fifth attempt (docs/model-notes.md)
  e: 2.2             # Table 4.1 spring exponent
  cmax: 350.0        # N s/m; tuned with the walking controller (Table 4.1 prints 1500; docs/model-notes.md, fifth attempt)
  dmax: 0.001        # m; Table 4.1 "1mm" penetration at full damping
  mu: 0.4            # Table 4.1 friction coefficient
  v_slip: 0.01       # m/s; assumption: the thesis uses sgn(xdot); smoothing keeps the stiff stepper's Jacobian bounded.  0.1 m/s let the stance foot creep (friction only half of mu N at 0.05 m/s); 0.01 m/s does not
  floor_y: 0.0       # m; assumption: floor at world y = 0

# ---------------------------------------------------------------------------
# Joint trajectories, thesis Eq. 3.5 (rad, in the thesis's angle convention),
# t = 0 at right heel contact; the left leg runs half a period later (Eq. 3.6).
# Thesis angles: hip + = extension, knee + = flexion, ankle + = dorsiflexion.
# Model coordinate q = sign*theta + offset: hip sign -1, knee sign -1, ankle +1.
#
# Deviation from Table A.2 (docs/model-notes.md, "Fourth attempt"): Table A.2 is
# Winter's joint angles, which on this model's segment lengths (thigh 0.44 m,
# shank 0.376 m, the gait2d foot) give an inconsistent kinematic walk (2 %
# double support, heel strike from 1.8 cm).  These coefficients are produced by
#   gait fit --joint-def ik --ik direction --consistent --model models/normal.yaml
# (runtime/rt_fit, docs/trajectories.md): inverse kinematics of Winter's raw
# markers (data/raw/WinterTableA1_BMClab.txt, frames 28-97) on this leg — knee =
# the angle between the thigh and shank marker lines, thigh turned so the
# hip->ankle line lies along Winter's, foot along the heel-toe marker line —
# then a least-squares refit of the 33 coefficients against those angles plus
# kinematic-walk residuals for Winter's events (double support 0-0.109, stance
# foot flat 0.08-0.35, 1.5 cm swing clearance).  Residual RMS against the IK
# angles: hip 0.039, knee 0.042, ankle 0.043 rad.  Kinematic walk
# (bench_sim_probe MODEL kin): heel contact 0.995, toe-off 0.60, double support
# 2 x 0.105, flat 0.09-0.365, stride 1.226 m (1.243 m/s at clock rate 1).
# Offsets 0: the foot's zero is the heel-toe line level (the model's two contact
# points are level), so no ankle shift is needed.  The hip pattern is the
# thigh's absolute angle (controller.balance.hip_absolute).  No ankle pattern:
# the ankle is prosthetic (same hip and knee as models/normal.yaml).
trajectories:
  period: 0.987      # s; Winter's stride, data/winter2009_appendixA_stride_summary.csv
  left_phase: 0.5    # fraction of the period, thesis Eq. 3.6 (k pi shift)
  joints:
    hip:
      sign: -1
      offset: 0.0
      c0: -0.101071
      a: [0.093521, 0.026162, -0.013649, 0.003043, 0.001582]
      b: [-0.318584, 0.057771, 0.015530, 0.015039, 0.005215]
    knee:
      sign: -1
      offset: 0.0
      c0: 0.372681
      a: [-0.328257, 0.152589, 0.089001, 0.024681, -0.005892]
      b: [-0.098131, -0.227584, -0.009053, 0.003618, 0.000419]

# ---------------------------------------------------------------------------
# Controller, thesis 6.3.
controller:
  # Joint PD gains, Eq. 6.8, thesis Table 6.2.  The table prints N m/degree and
  # N m/(degree s); read per RADIAN: the LQR design of 6.3.3 (the optimiser's
  # starting point) gives Kp = 1000, Kd = 10 in SI, and these values are that
  # design tuned, with plausible torques (2625 N m/rad x 0.05 rad = 131 N m).
  # Read per degree they would be 57.3 times larger.
  # The walker's gains below are tuned on the contact-consistent pattern
  # (docs/model-notes.md, "Fifth attempt"); the printed Table 6.2 values are in
  # the comments (until the fifth attempt the walker used 0.3 x those).
  joints:
    hip:   {kp: 6000.0, kd: 75.0}   # Table 6.2 prints 2625 N m/deg, 19.4 N m/(deg s)
    knee:  {kp: 693.9, kd: 103.8}   # common to the three walkers (docs/model-notes.md, eighth attempt); was 932.0, 43.62; printed 1984, 12.5
  # Balance loops, Eq. 6.2-6.3, thesis Table 6.1, converted from the printed
  # per-degree units to radians (1 deg = pi/180 rad); the runtime work revisits them.
  # Every key after theta1_nom is this project's (docs/model-notes.md,
  # "Extensions"), internal joint torques only (no external support, 6.2.2).
  balance:
    enabled: false        # the loops of Eq. 6.2-6.3 destabilise at every gain tried (docs/model-notes.md); gains kept for the optimiser
    v_des: 0.8            # common to the three walkers (docs/model-notes.md, eighth attempt); was 1.117; the thesis's 1.2 (6.3.2.2) lets the SACH walker fall
    kp_pitch: 0.5729578   # s/rad;  printed 0.01 s/degree  x 180/pi
    ki_pitch: 151.83380   # 1/rad;  printed 2.65 s/(s degree) x 180/pi
    kp_vel: 0.06544985    # rad s/m; printed 3.75 degree s/m x pi/180
    ki_vel: 0.004712389   # rad/m;  printed 0.27 degree/m  x pi/180
    theta1_nom: 0.0       # rad; assumption: the thesis gives no value; 0 = legs at their kinematic orientation under a vertical trunk
    pitch_sign: 1.0       # sign of Eq. 6.3 (both tried, docs/model-notes.md)
    tofs_tau: 0.05        # s; t_ofs follows its command through this lag (breaks the theta_1 -> t_ofs loop)
    tofs_max: 0.5         # s; |t_ofs command| limit (tanh)
    gain_scale: 1.0       # x every controller.joints gain (above; 0.3 of Table 6.2 until the fifth attempt)
    hip_absolute: true    # the hip trajectory is the thigh's absolute angle (trajectories.joints.hip)
    trunk_servo: true     # Pratt's decomposition (thesis 2.5): the stance hip holds the trunk upright
    kp_trunk: 1141        # common to the three walkers (docs/model-notes.md, eighth attempt); was 3000.0
    kd_trunk: 31.04       # common to the three walkers (docs/model-notes.md, eighth attempt); was 89.54
    pitch_des: -0.0769    # common to the three walkers (docs/model-notes.md, eighth attempt); was -0.0321
    c_v: 0.0769           # common to the three walkers (docs/model-notes.md, eighth attempt); was 0.1302
    c_d: 0.0              # rad per m; placement on the COM position (0.3 falls)
    d_nom: 0.0            # m
    k_lean: 0.0           # rad per (m/s); lean target from the speed error (0.1-0.4 tried: no slower gait)
    lean_max: 0.3         # rad
    k_clock: 0.9033       # common to the three walkers (docs/model-notes.md, eighth attempt); was 0.9823
    rate_max: 0.1325      # common to the three walkers (docs/model-notes.md, eighth attempt); was 0.095
    blend: 0.01           # stance-role handover over this fraction of the period (0 also walks; 0.02: 1.65 BW)
    stance_end: 0.6206    # common to the three walkers (docs/model-notes.md, eighth attempt); was 0.62
    swing_tau_max: 293.8  # common to the three walkers (docs/model-notes.md, eighth attempt); was 141.4; N m, swing hip law saturation
    kp_stance_knee: 186.2 # common to the three walkers (docs/model-notes.md, eighth attempt); was 321.1
    kd_stance_knee: 27.92 # common to the three walkers (docs/model-notes.md, eighth attempt); was 28.48
    kp_stance_ankle: 1358 # common to the three walkers (docs/model-notes.md, eighth attempt); was 2500.0
    kd_stance_ankle: 47.99 # common to the three walkers (docs/model-notes.md, eighth attempt); was 35.0
