# expect: 30: legs.muscles[0].arms_cm.kneee: unknown joint 'kneee' (did you mean 'knee'?)
name: bad
simulation: {t_end: 1.0, rtol: 1.0e-6, atol: 1.0e-8, out_rate: 100, gravity: 9.81}
bodies:
  - name: pelvis
    mass: 1.0
    izz: 0.1
    length: 0.1
    com: [0.0, 0.05]
    joint: {name: root, type: root}
legs:
  bodies:
    - name: thigh
      parent: pelvis
      mass: 1.0
      izz: 0.1
      length: 0.4
      com: [0.0, -0.2]
      joint: {name: hip, type: passive, pos: [0.0, 0.0], k: 0, c: 0, rest: 0}
    - name: shank
      parent: thigh
      mass: 1.0
      izz: 0.1
      length: 0.4
      com: [0.0, -0.2]
      joint: {name: knee, type: passive, pos: [0.0, -0.4], k: 0, c: 0, rest: 0}
  muscles:
    - name: vasti
      pcsa_cm2: 200
      arms_cm: {kneee: 4.5}
