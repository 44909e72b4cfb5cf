# expect: 19: bodies[2].parent: cyclic parent: body 'a' is its own ancestor
name: bad
simulation: {t_end: 1.0, rtol: 1.0e-6, atol: 1.0e-8, out_rate: 100, gravity: 9.81}
bodies:
  - name: rod
    mass: 1.0
    izz: 0.1
    length: 1.0
    com: [0.0, -0.5]
    joint: {name: pin, type: pin, pos: [0.0, 0.0]}
  - name: hangs_off_cycle
    parent: a
    mass: 1.0
    izz: 0.1
    length: 1.0
    com: [0.0, -0.5]
    joint: {name: j0, type: passive, pos: [0.0, -1.0], k: 0, c: 0, rest: 0}
  - name: a
    parent: b
    mass: 1.0
    izz: 0.1
    length: 1.0
    com: [0.0, -0.5]
    joint: {name: j1, type: passive, pos: [0.0, -1.0], k: 0, c: 0, rest: 0}
  - name: b
    parent: a
    mass: 1.0
    izz: 0.1
    length: 1.0
    com: [0.0, -0.5]
    joint: {name: j2, type: passive, pos: [0.0, -1.0], k: 0, c: 0, rest: 0}
