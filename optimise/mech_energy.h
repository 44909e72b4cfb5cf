/* mech_energy.h — the classical mechanical-energy estimates of walking
 * (thesis 2.3.1), from per-sample segment kinematics.
 *
 * Inputs, for ns samples and nb rigid segments (planar):
 *   com[(k*nb + i)*2 + {0,1}]   segment i's COM position at sample k, m (x forward, y up)
 *   vcom[(k*nb + i)*2 + {0,1}]  its velocity, m/s
 *   omega[k*nb + i]             its absolute angular velocity, rad/s
 *   mass[i] kg, izz[i] kg m^2 (about the COM), g m/s^2 (potential m g y).
 * Energies of segment i at sample k (Eq. 2.7): KE = m v^2/2, RE = I w^2/2, PE = m g y.
 * Sums over samples are sums of absolute changes between consecutive samples,
 * so every estimate counts positive and negative work alike (the thesis's
 * equal weighting); all are in J.  No allocation.
 */
#ifndef MECH_ENERGY_H
#define MECH_ENERGY_H

typedef struct me_segments {
  int ns, nb;
  const double *com, *vcom, *omega; /* see above */
  const double *mass, *izz;         /* [nb] */
  double g;                         /* m/s^2 */
} me_segments;

/* Eq. 2.5 (Cavagna): E_tot = E_p + E_kf + E_kv of the whole-body COM
 * (mass-weighted mean of the segments), W = sum_k |Delta E_tot|. */
double me_com_work(const me_segments *s);

/* Eq. 2.9 (Norman, no transfers): sum_i sum_k |dKE| + |dRE| + |dPE|. */
double me_seg_no_transfer(const me_segments *s);

/* Eq. 2.10 (transfer within each segment): sum_i sum_k |d(KE + RE + PE)|. */
double me_seg_within(const me_segments *s);

/* Eq. 2.11 (Winter, transfer between segments too): sum_k |d sum_i E_i|. */
double me_seg_between(const me_segments *s);

/* Eq. 2.16: W = integral |sum_j M_j thetadot_j| dt by the trapezoid rule over
 * ns samples at t (s); M[k*nj + j] net joint torque (N m) and thd[k*nj + j]
 * joint angular velocity (rad/s) in the same sign convention. */
double me_joint_power_work(int ns, int nj, const double *t, const double *M,
                           const double *thd);

/* Instantaneous total joint power sum_j M_j thetadot_j at sample k, W. */
double me_joint_power(int nj, const double *M, const double *thd);

#endif
