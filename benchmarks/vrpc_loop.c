/* Speed-of-light reference for benchmarks/bench_vrpc.py: the Virtual RPC loop of
 * equiroad.models.kernels.vrpc_chunk written as a straightforward C loop with the same
 * arithmetic (built with gcc -O2 by the benchmark, called through ctypes). */
#include <math.h>

long vrpc_loop(const double *phi, const double *gam, const double *c_acc, const double *d_acc,
               const double *accel, const double *z_pre, const double *v_pre, long n_samples,
               double sample_dt, long n_sub, double kp, double ki, double kd, double *state,
               double *out_h, double *out_accel, double accel_limit)
{
    const double dt = sample_dt / n_sub, half_dt = 0.5 * dt;
    double x0 = state[0], x1 = state[1], x2 = state[2], x3 = state[3];
    double ei = state[4], e_prev = state[5], edd_prev = state[6];
    long diverged = -1;
    for (long k = 0; k < n_samples && diverged < 0; ++k) {
        const double a0 = accel[k], z0 = z_pre[k], v0 = v_pre[k];
        const int last = k == n_samples - 1;
        const double slope = last ? 0.0 : (accel[k + 1] - a0) / sample_dt;
        for (long j = 0; j < n_sub; ++j) {
            const double tau = j * dt;
            const double a_meas = a0 + slope * tau;
            const double zp = z0 + tau * (v0 + tau * (0.5 * a0 + tau * slope / 6.0));
            const double vp = v0 + tau * (a0 + 0.5 * tau * slope);
            const double e = zp - x2, ed = vp - x3;
            ei += half_dt * (e_prev + e);
            const double h = zp + kp * e + ki * ei + kd * ed;
            const double hd = vp + kp * ed + ki * e + kd * edd_prev;
            const double a_sim = c_acc[0] * x0 + c_acc[1] * x1 + c_acc[2] * x2 + c_acc[3] * x3
                                 + d_acc[0] * h + d_acc[1] * hd;
            const double edd = a_meas - a_sim;
            if (j == 0) {
                out_h[k] = h;
                out_accel[k] = a_sim;
                if (!(fabs(edd) <= accel_limit)) { diverged = k; break; }
                if (last) break;
            }
            const double n0 = phi[0] * x0 + phi[1] * x1 + phi[2] * x2 + phi[3] * x3 + gam[0] * h + gam[1] * hd;
            const double n1 = phi[4] * x0 + phi[5] * x1 + phi[6] * x2 + phi[7] * x3 + gam[2] * h + gam[3] * hd;
            const double n2 = phi[8] * x0 + phi[9] * x1 + phi[10] * x2 + phi[11] * x3 + gam[4] * h + gam[5] * hd;
            const double n3 = phi[12] * x0 + phi[13] * x1 + phi[14] * x2 + phi[15] * x3 + gam[6] * h + gam[7] * hd;
            x0 = n0; x1 = n1; x2 = n2; x3 = n3;
            e_prev = e;
            edd_prev = edd;
        }
    }
    state[0] = x0; state[1] = x1; state[2] = x2; state[3] = x3;
    state[4] = ei; state[5] = e_prev; state[6] = edd_prev;
    return diverged;
}
