# expect: 12: contacts[0].body: unknown body 'rdo' (did you mean 'rod'?)
name: bad
simulation: {t_end: 1.0, rtol: 1.0e-6, atol: 1.0e-8, out_rate: 100, gravity: 9.81}
bodies:
  - name: rod
    mass: 1.0
    izz: 0.1
    length: 1.0
    com: [0.0, -0.5]
    joint: {name: pin, type: pin, pos: [0.0, 0.0]}
contacts:
  - {name: tip, body: rdo, pos: [0.0, -1.0]}
contact_law: {k: 1.0e6, e: 1.5, cmax: 100, dmax: 0.001, mu: 0.5, v_slip: 0.1, floor_y: -2}
