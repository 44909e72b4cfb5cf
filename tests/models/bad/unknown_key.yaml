# expect: 9: bodies[0].mas: unknown key (did you mean 'mass'?)
name: bad
simulation: {t_end: 1.0, rtol: 1.0e-6, atol: 1.0e-8, out_rate: 100, gravity: 9.81}
bodies:
  - name: rod
    izz: 0.1
    length: 1.0
    com: [0.0, -0.5]
    mas: 1.0
    joint: {name: pin, type: pin, pos: [0.0, 0.0]}
