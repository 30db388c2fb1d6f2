//! The equations of motion of [`super`] for a number of links known at compile time.
//!
//! The same arithmetic as the slice path of `SnakeModel::accelerations_in` and
//! `SnakeModel::rk4_step_in`, operation for operation and in the same order (Rust
//! neither contracts `a * b + c` into a fused multiply-add nor reassociates sums), on
//! arrays of length $N$: the loops unroll, the bounds checks go, and the matrices and RK4
//! stages live on the stack. So every result is the same bits as the slice path's (test
//! `fixed_sizes_give_the_slice_paths_bits`); only the number of instructions changes.

// Indexed loops, so that each line reads as its counterpart in the slice path.
#![allow(clippy::needless_range_loop)]

use super::{SnakeModel, SnakeState};
use qdsega::math;

/// Calls `$f::<N>($args)` for the `N` equal to `$n` among the sizes that have a fixed
/// kernel, or evaluates `$other` for any other size.
macro_rules! with_fixed_size {
    ($n:expr, $f:ident($($args:expr),*), $other:expr) => {
        match $n {
            2 => $f::<2>($($args),*),
            3 => $f::<3>($($args),*),
            4 => $f::<4>($($args),*),
            5 => $f::<5>($($args),*),
            6 => $f::<6>($($args),*),
            7 => $f::<7>($($args),*),
            8 => $f::<8>($($args),*),
            9 => $f::<9>($($args),*),
            10 => $f::<10>($($args),*),
            11 => $f::<11>($($args),*),
            12 => $f::<12>($($args),*),
            _ => $other,
        }
    };
}
pub(super) use with_fixed_size;

/// An $N\times N$ row-major matrix of the model as rows of length $N$.
fn rows<const N: usize>(flat: &[f64]) -> &[[f64; N]; N] {
    flat.as_chunks::<N>().0.try_into().expect("an N×N matrix of the model")
}

fn array<const N: usize>(x: &[f64]) -> &[f64; N] {
    x.try_into().expect("a vector of N entries")
}

fn array_mut<const N: usize>(x: &mut [f64]) -> &mut [f64; N] {
    x.try_into().expect("a vector of N entries")
}

/// $\ddot\theta$ (into `out`) and $\ddot p$ (returned) for links at angles `theta` with
/// rates `theta_dot`, centre-of-mass velocity `p_dot` and joint torques `u` ($N-1$ entries).
pub(super) fn accelerations<const N: usize>(
    model: &SnakeModel,
    theta: &[f64; N],
    theta_dot: &[f64; N],
    p_dot: [f64; 2],
    u: &[f64],
    out: &mut [f64; N],
) -> [f64; 2] {
    let u = &u[..N - 1];
    let (v, k, kt) = (rows::<N>(&model.v), rows::<N>(&model.k), rows::<N>(&model.kt));
    let (l, m, j) = (model.l, model.m, model.j);
    let (ct, cn) = (model.params.c_t, model.params.c_n);
    let ml2 = m * l * l;
    let mut sin = [0.0; N];
    let mut cos = [0.0; N];
    for i in 0..N {
        (sin[i], cos[i]) = math::sin_cos(theta[i]);
    }
    let mut fx = [0.0; N];
    let mut fy = [0.0; N];
    let mut fx_sum = 0.0;
    let mut fy_sum = 0.0;
    for i in 0..N {
        let mut xd = 0.0;
        let mut yd = 0.0;
        for jj in 0..N {
            let a = kt[i][jj] * theta_dot[jj];
            xd += a * sin[jj];
            yd -= a * cos[jj];
        }
        let xd = l * xd + p_dot[0];
        let yd = l * yd + p_dot[1];
        let (si, ci) = (sin[i], cos[i]);
        let cross = (ct - cn) * si * ci;
        fx[i] = -(ct * ci * ci + cn * si * si) * xd - cross * yd;
        fy[i] = -cross * xd - (ct * si * si + cn * ci * ci) * yd;
        fx_sum += fx[i];
        fy_sum += fy[i];
    }
    let mut mass = [[0.0; N]; N];
    let mut rhs = [0.0; N];
    for i in 0..N {
        let (si, ci) = (sin[i], cos[i]);
        let mut w_term = 0.0;
        let mut kfx = 0.0;
        let mut kfy = 0.0;
        for jj in 0..N {
            let (sj, cj) = (sin[jj], cos[jj]);
            if jj <= i {
                mass[i][jj] = ml2 * v[i][jj] * (si * sj + ci * cj);
            }
            let w = theta_dot[jj];
            w_term += ml2 * v[i][jj] * (si * cj - ci * sj) * w * w;
            kfx += k[i][jj] * fx[jj];
            kfy += k[i][jj] * fy[jj];
        }
        mass[i][i] += j;
        let mut dtu = 0.0;
        if i < N - 1 {
            dtu += u[i];
        }
        if i > 0 {
            dtu -= u[i - 1];
        }
        rhs[i] = dtu - w_term + l * si * kfx - l * ci * kfy;
    }
    if cholesky_solve(&mut mass, &mut rhs) {
        *out = rhs;
    } else {
        *out = [f64::NAN; N];
    }
    let nm = N as f64 * m;
    [fx_sum / nm, fy_sum / nm]
}

/// [`accelerations`] of state `s` (its lengths checked by the caller), into `out`.
pub(super) fn accelerations_of<const N: usize>(
    model: &SnakeModel,
    s: &SnakeState,
    u: &[f64],
    out: &mut [f64],
) -> [f64; 2] {
    accelerations::<N>(model, array(&s.theta), array(&s.theta_dot), s.p_dot, u, array_mut(out))
}

/// `cholesky_solve_in_place` on an $N\times N$ array: the same operations.
fn cholesky_solve<const N: usize>(a: &mut [[f64; N]; N], b: &mut [f64; N]) -> bool {
    for j in 0..N {
        let mut d = a[j][j];
        for k in 0..j {
            d -= a[j][k] * a[j][k];
        }
        if !(d > 0.0 && d.is_finite()) {
            return false;
        }
        let ljj = d.sqrt();
        a[j][j] = ljj;
        for i in j + 1..N {
            let mut x = a[i][j];
            for k in 0..j {
                x -= a[i][k] * a[j][k];
            }
            a[i][j] = x / ljj;
        }
    }
    for i in 0..N {
        let mut x = b[i];
        for k in 0..i {
            x -= a[i][k] * b[k];
        }
        b[i] = x / a[i][i];
    }
    for i in (0..N).rev() {
        let mut x = b[i];
        for k in i + 1..N {
            x -= a[k][i] * b[k];
        }
        b[i] = x / a[i][i];
    }
    true
}

/// One classical RK4 step of `dt` seconds with torques `u` held, on a state of $N$ links.
pub(super) fn rk4_step<const N: usize>(model: &SnakeModel, s: &mut SnakeState, u: &[f64], dt: f64) {
    let theta = array_mut::<N>(&mut s.theta);
    let mut k_vel = [[0.0; N]; 4];
    let mut k_acc = [[0.0; N]; 4];
    let mut k_pvel = [[0.0; 2]; 4];
    let mut k_pacc = [[0.0; 2]; 4];
    let coeff = [0.0, 0.5 * dt, 0.5 * dt, dt];
    {
        let theta_dot = array::<N>(&s.theta_dot);
        k_vel[0] = *theta_dot;
        k_pvel[0] = s.p_dot;
        k_pacc[0] = accelerations::<N>(model, theta, theta_dot, s.p_dot, u, &mut k_acc[0]);
    }
    let theta_dot = array::<N>(&s.theta_dot);
    for q in 1..4 {
        let h = coeff[q];
        let mut st = [0.0; N];
        let mut st_dot = [0.0; N];
        for i in 0..N {
            st[i] = theta[i] + h * k_vel[q - 1][i];
            st_dot[i] = theta_dot[i] + h * k_acc[q - 1][i];
        }
        // The stage's position is not an input of the accelerations: only its rates are.
        let mut sp_dot = [0.0; 2];
        for c in 0..2 {
            sp_dot[c] = s.p_dot[c] + h * k_pacc[q - 1][c];
        }
        k_vel[q] = st_dot;
        k_pvel[q] = sp_dot;
        let mut acc = [0.0; N];
        k_pacc[q] = accelerations::<N>(model, &st, &st_dot, sp_dot, u, &mut acc);
        k_acc[q] = acc;
    }
    let w = dt / 6.0;
    for i in 0..N {
        theta[i] += w * (k_vel[0][i] + 2.0 * k_vel[1][i] + 2.0 * k_vel[2][i] + k_vel[3][i]);
    }
    let theta_dot = array_mut::<N>(&mut s.theta_dot);
    for i in 0..N {
        theta_dot[i] += w * (k_acc[0][i] + 2.0 * k_acc[1][i] + 2.0 * k_acc[2][i] + k_acc[3][i]);
    }
    for c in 0..2 {
        s.p[c] += w * (k_pvel[0][c] + 2.0 * k_pvel[1][c] + 2.0 * k_pvel[2][c] + k_pvel[3][c]);
        s.p_dot[c] += w * (k_pacc[0][c] + 2.0 * k_pacc[1][c] + 2.0 * k_pacc[2][c] + k_pacc[3][c]);
    }
}
