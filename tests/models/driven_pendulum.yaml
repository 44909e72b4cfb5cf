# driven_pendulum.yaml — the driven pendulum of thesis 3.1.2 (Figure 3.1): the
# rod of tests/models/pendulum.yaml with its pin driven by a motor torque that
# tracks theta = A cos(omega t) (thesis Eq. 3.3), A = 5 deg, omega = 2.711 rad/s,
# for 6 s.
name: driven_pendulum

simulation:
  t_end: 6.0         # s, thesis 3.1.2
  rtol: 1.0e-8
  atol: 1.0e-10
  out_rate: 100.0
  gravity: 9.81

bodies:
  - name: rod
    mass: 1.0
    izz: 0.3333333333333333   # m l^2 / 12
    length: 2.0
    com: [0.0, -1.0]
    joint: {name: pin, type: pin, pos: [0.0, 0.0], driven: true}

# A cos(omega t) as a one-harmonic series: period 2 pi / omega, B1 = A.
trajectories:
  period: 2.3176633    # s, 2 pi / 2.711
  joints:
    pin:
      sign: 1          # the pin angle is already the model coordinate (CCW +)
      offset: 0.0
      c0: 0.0
      a: [0.0]
      b: [0.08726646]  # rad, 5 deg

controller:
  joints:
    # assumption: the thesis drove this joint kinematically; the PD gains are
    # the LQR design of thesis 6.3.3 (Kp = 1000 N m/rad, Kd = 10 N m s/rad),
    # stiff against the rod's 1.33 kg m^2 about the pin.
    pin: {kp: 1000.0, kd: 10.0}
