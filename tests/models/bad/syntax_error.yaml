# expect: 7: yaml: did not find expected ',' or ']' while parsing a flow sequence (line 6)
name: bad
simulation: {t_end: 1.0, rtol: 1.0e-6, atol: 1.0e-8, out_rate: 100, gravity: 9.81}
bodies:
  - name: rod
    com: [0.0, -0.5
    mass: 1.0
