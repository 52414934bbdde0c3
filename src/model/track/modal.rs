//! Complex modes of one part (in-phase or anti-phase) of the ring track, and their exact
//! time stepping under a moving point force (docs/track.md, section 3).
//!
//! **Modes.** On each wave `mu_m = 2 pi m / N`, `m = 0..=N/2`, the bay's `M, C, K`
//! ([`super::supports::Bay::matrices`]) are turned into first-order form in the basis of
//! their undamped modes (`M = L L^H`, `L^-1 K L^-H = Phi Omega^2 Phi^H`, state
//! `y = [Omega z; z']`, `q = L^-H Phi z`):
//!
//! ```text
//!     y' = A y + [0; Phi^H L^-1 F],      A = [[0, Omega], [-Omega, -Phi^H L^-1 C L^-H Phi]]
//! ```
//!
//! which is well scaled (every entry is a frequency) and skew-Hermitian without damping.
//! `A = V Lambda V^-1` ([`super::eigen`]) diagonalises it whatever the damping (pads and
//! ballast damp the track non-proportionally, so undamped modes would not decouple):
//! `eta = V^-1 y`, `eta_p' = lambda_p eta_p + B_p F`, `Q = V_q eta`.
//!
//! **Ring.** The ring's dofs are `q_j = sum_m Q_m e^{i mu_m j}` (waves `m` and `N - m` are
//! complex conjugates, so `m > N/2` is folded into weight 2). A force `f` (N, upward on the
//! rail) at a point `xi` of bay `j` gives `F_m = (1/N) e^{-i mu j} conj(r_mu(xi)) f`, `r_mu`
//! the interpolation row of the rail displacement there. Measured in the frame of the
//! wheel's bay, `eta~ = e^{i mu j} eta`, the phase cancels:
//!
//! ```text
//!     eta~_p' = lambda_p eta~_p + b_p(xi) f,        w(xi) = Re sum_p c_p(xi) eta~_p
//! ```
//!
//! with `c_p`, `b_p` per element four complex numbers each (weight, wrap phase and `1/N`
//! folded in), so a point costs two 4-term sums per mode. When the wheel enters the next
//! bay, every `eta~_p` turns by `e^{i mu_p}`.
//!
//! **Truncation and static correction.** Modes with `|lambda| / 2 pi` above the cutoff are
//! dropped; their static flexibility `S_m = K(mu)^-1 + sum_kept V_q,p B_p / lambda_p` is
//! added as an instantaneous term `R(xi) f` (the mode-acceleration method), so that static
//! deflections are exact.
//!
//! **Stepping.** Over a step `h` the force on each mode, `g_p(t) = b_p(xi(t)) f(t)`, is taken
//! linear between its values at the ends (first-order hold); then, exactly,
//!
//! ```text
//!     eta~_p(t+h) = e^{z} eta~_p(t) + h (phi_1(z) - phi_2(z)) g_p(t) + h phi_2(z) g_p(t+h),
//!     z = lambda_p h,  phi_1 = (e^z - 1)/z,  phi_2 = (e^z - 1 - z)/z^2,
//! ```
//!
//! so the rail displacement at the end of the step is affine in the force then:
//! `w(t+h) = w_0 + G f(t+h)`, `G = Re sum_p c_p h phi_2 b_p + R` (the step compliance),
//! which lets the contact be solved implicitly at the end of the step.

use nalgebra::{DMatrix, DVector};

use super::eigen::{eigen, product, C64};
use super::supports::{Bay, Point};

/// The modes of one wave.
#[derive(Debug, Clone)]
pub(crate) struct Decomposition {
    /// Eigenvalues, 1/s (`2r` of them for the `r` undamped modes of the basis).
    pub lambda: Vec<C64>,
    /// Displacement part of the eigenvectors, `n x 2r`.
    pub vq: DMatrix<C64>,
    /// Input matrix in modal coordinates, `2r x n`.
    pub b: DMatrix<C64>,
    /// Static flexibility `K(mu)^-1`.
    pub flexibility: DMatrix<C64>,
    /// Undamped natural frequencies, rad/s (ascending).
    pub undamped: Vec<f64>,
}

fn hermitian_part(m: &DMatrix<C64>) -> DMatrix<C64> {
    (m + m.adjoint()) * C64::new(0.5, 0.0)
}

/// Complex modes of `M q'' + C q' + K q = F` (module documentation); every eigenpair and
/// the inverse are checked by their residuals.
///
/// Only the undamped modes with `omega <= basis_cutoff` (rad/s) enter the complex
/// eigenproblem: far above the modes that are kept, the finite-element rail's own modes
/// (tens of kHz) couple to them only through the pad and ballast dampers, which they hardly
/// move; their static flexibility stays in `flexibility` (exact `K^-1`), so the static
/// correction still makes static deflections exact. docs/track.md, section 3.3 checks the
/// result against the direct solution.
///
/// The dense products go through [`product`] (real kernels), and the damping enters the
/// reduced basis only through the dofs it acts on (`C` is zero elsewhere: the pads and the
/// ballast): `Phi^H L^-1 C L^-H Phi = T_D^H C_DD T_D`, `T = L^-H Phi` restricted to those
/// rows; the input matrix `W Phi^H L^-1 = W T^H`. `tests` hold the result equal to the
/// direct products (`decompose_reference`).
pub(crate) fn decompose(
    m: &DMatrix<C64>,
    c: &DMatrix<C64>,
    k: &DMatrix<C64>,
    basis_cutoff: f64,
) -> Result<Decomposition, String> {
    let n = m.nrows();
    let linv = inverse_mass_factor(m)?;
    let linv_h = linv.adjoint();
    let kt_full = hermitian_part(&product(&product(&linv, k), &linv_h));
    let (omega2, undamped, phi_all) = undamped_modes(&kt_full)?;
    let t_all = product(&linv_h, &phi_all);
    // K^-1 = sum_r t_r t_r^H / omega_r^2.
    let t_scaled = DMatrix::from_fn(n, n, |i, r| t_all[(i, r)] / omega2[r]);
    let flexibility = product(&t_scaled, &t_all.adjoint());
    let (phi, omega) = reduced_basis(
        &phi_all,
        &omega2,
        &undamped,
        &linv,
        c,
        &kt_full,
        basis_cutoff,
    )?;
    let r = omega.len();
    let t = product(&linv_h, &phi);
    // The dofs the damping acts on.
    let damped: Vec<usize> = (0..n)
        .filter(|&j| {
            (0..n).any(|i| c[(i, j)] != C64::new(0.0, 0.0) || c[(j, i)] != C64::new(0.0, 0.0))
        })
        .collect();
    let t_d = t.select_rows(&damped);
    let c_d = hermitian_part(&c.select_rows(&damped).select_columns(&damped));
    let chat = t_d.adjoint() * &c_d * &t_d;
    let (values, v) = state_modes(&omega, &chat)?;
    let w = v
        .clone()
        .try_inverse()
        .ok_or("eigenvectors are linearly dependent (defective state matrix)")?;
    let identity_error = (product(&v, &w) - DMatrix::<C64>::identity(2 * r, 2 * r)).norm();
    if identity_error.is_nan() || identity_error > 1e-8 {
        return Err(format!(
            "eigenvector basis is ill-conditioned: |V V^-1 - I| = {identity_error:e}"
        ));
    }
    let t_over_omega = DMatrix::from_fn(n, r, |i, j| t[(i, j)] / omega[j]);
    let vq = product(&t_over_omega, &v.rows(0, r).into_owned());
    let b = product(&w.columns(r, r).into_owned(), &t.adjoint());
    Ok(Decomposition {
        lambda: values.iter().copied().collect(),
        vq,
        b,
        flexibility,
        undamped,
    })
}

/// `L^-1` of the mass matrix's Cholesky factor `M = L L^H`.
fn inverse_mass_factor(m: &DMatrix<C64>) -> Result<DMatrix<C64>, String> {
    let n = m.nrows();
    let l = nalgebra::linalg::Cholesky::new(hermitian_part(m))
        .ok_or("mass matrix not positive definite")?
        .l();
    Ok(l.solve_lower_triangular(&DMatrix::identity(n, n))
        .ok_or("mass matrix singular")?)
}

/// Undamped modes, ascending: `(omega^2, omega, Phi)` (rad/s, unit columns).
type UndampedModes = (Vec<f64>, Vec<f64>, DMatrix<C64>);

/// The undamped modes of the mass-normalised stiffness `kt_full`.
fn undamped_modes(kt_full: &DMatrix<C64>) -> Result<UndampedModes, String> {
    let n = kt_full.nrows();
    let eig = nalgebra::linalg::SymmetricEigen::try_new(kt_full.clone(), f64::EPSILON, 100_000)
        .ok_or("undamped eigenproblem did not converge")?;
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    let omega2: Vec<f64> = order.iter().map(|&i| eig.eigenvalues[i]).collect();
    if omega2.iter().any(|w| !(*w > 0.0 && w.is_finite())) {
        return Err("stiffness matrix not positive definite (a support is missing)".into());
    }
    let undamped: Vec<f64> = omega2.iter().map(|w| w.sqrt()).collect();
    let phi_all = DMatrix::from_fn(n, n, |i, j| eig.eigenvectors[(i, order[j])]);
    Ok((omega2, undamped, phi_all))
}

/// The reduced basis of [`decompose`] (in the mass-normalised coordinates of `kt_full`, its
/// undamped modes `phi_all` with `omega2`, ascending): the undamped modes up to the basis
/// cutoff (at least one), plus the dropped modes' static response to a force at each damped
/// dof (the pads' and the ballast's dampers push there): with it, the kept modes feel the
/// dampers' coupling through the dropped modes quasi-statically (modal truncation
/// augmentation). Returns the basis' columns and their frequencies, rad/s.
fn reduced_basis(
    phi_all: &DMatrix<C64>,
    omega2: &[f64],
    undamped: &[f64],
    linv: &DMatrix<C64>,
    c: &DMatrix<C64>,
    kt_full: &DMatrix<C64>,
    basis_cutoff: f64,
) -> Result<(DMatrix<C64>, Vec<f64>), String> {
    let n = phi_all.nrows();
    let kept_undamped = undamped
        .iter()
        .filter(|&&w| w <= basis_cutoff)
        .count()
        .max(1);
    let mut basis: Vec<DVector<C64>> = (0..kept_undamped)
        .map(|j| phi_all.column(j).into_owned())
        .collect();
    let mut omega: Vec<f64> = undamped[..kept_undamped].to_vec();
    if kept_undamped < n {
        let mut extra: Vec<DVector<C64>> = Vec::new();
        for dof in (0..n).filter(|&j| c[(j, j)].norm() > 0.0) {
            let force = linv.column(dof);
            let mut x = DVector::<C64>::zeros(n);
            for (k, w2) in omega2.iter().enumerate().skip(kept_undamped) {
                let col = phi_all.column(k);
                x += col * (col.dotc(&force) / *w2);
            }
            for e in &extra {
                let proj = e.dotc(&x);
                x -= e * proj;
            }
            let norm = x.norm();
            let scale = (kept_undamped..n)
                .map(|k| phi_all.column(k).dotc(&force).norm() / omega2[k])
                .fold(0.0, f64::max);
            if norm > 1e-8 * scale {
                extra.push(x / C64::new(norm, 0.0));
            }
        }
        if !extra.is_empty() {
            let xm = DMatrix::from_columns(&extra);
            let ka = hermitian_part(&(xm.adjoint() * kt_full * &xm));
            let sub = nalgebra::linalg::SymmetricEigen::try_new(ka, f64::EPSILON, 100_000)
                .ok_or("attachment eigenproblem did not converge")?;
            let rotated = &xm * &sub.eigenvectors;
            for j in 0..extra.len() {
                let w2 = sub.eigenvalues[j];
                if w2.is_nan() || w2 <= 0.0 {
                    return Err("attachment vector without stiffness".into());
                }
                basis.push(rotated.column(j).into_owned());
                omega.push(w2.sqrt());
            }
        }
    }
    Ok((DMatrix::from_columns(&basis), omega))
}

/// The eigenvalues and eigenvectors of the first-order state matrix
/// `A = [[0, Omega], [-Omega, -chat]]` of [`decompose`], each pair checked by its residual.
fn state_modes(omega: &[f64], chat: &DMatrix<C64>) -> Result<(DVector<C64>, DMatrix<C64>), String> {
    let r = omega.len();
    let mut a = DMatrix::<C64>::zeros(2 * r, 2 * r);
    for i in 0..r {
        a[(i, r + i)] = C64::new(omega[i], 0.0);
        a[(r + i, i)] = C64::new(-omega[i], 0.0);
        for j in 0..r {
            a[(r + i, r + j)] = -chat[(i, j)];
        }
    }
    let (values, v) = eigen(&a).map_err(|e| e.to_string())?;
    let a_norm = a.iter().map(|x| x.norm()).fold(0.0, f64::max);
    let av = product(&a, &v);
    for p in 0..2 * r {
        let residual = (av.column(p) - v.column(p) * values[p]).norm();
        if residual.is_nan() || residual > 1e-10 * a_norm {
            return Err(format!(
                "eigenpair {p} has residual {residual:e} (|A| = {a_norm:e})"
            ));
        }
    }
    Ok((values, v))
}

/// [`decompose`] as it was written first, every product nalgebra's complex one and the
/// damping through all dofs (the reduced basis and the damped eigenproblem shared): the
/// reference the tests hold it to.
#[cfg(test)]
fn decompose_reference(
    m: &DMatrix<C64>,
    c: &DMatrix<C64>,
    k: &DMatrix<C64>,
    basis_cutoff: f64,
) -> Result<Decomposition, String> {
    let n = m.nrows();
    let linv = inverse_mass_factor(m)?;
    let kt_full = hermitian_part(&(&linv * k * linv.adjoint()));
    let ct = hermitian_part(&(&linv * c * linv.adjoint()));
    let (omega2, undamped, phi_all) = undamped_modes(&kt_full)?;
    let t_all = linv.adjoint() * &phi_all;
    let flexibility = DMatrix::from_fn(n, n, |i, j| {
        (0..n)
            .map(|r| t_all[(i, r)] * t_all[(j, r)].conj() / omega2[r])
            .sum::<C64>()
    });
    let (phi, omega) = reduced_basis(
        &phi_all,
        &omega2,
        &undamped,
        &linv,
        c,
        &kt_full,
        basis_cutoff,
    )?;
    let r = omega.len();
    let chat = phi.adjoint() * &ct * &phi;
    let (values, v) = state_modes(&omega, &chat)?;
    let w = v
        .clone()
        .try_inverse()
        .ok_or("eigenvectors are linearly dependent (defective state matrix)")?;
    let identity_error = (&v * &w - DMatrix::<C64>::identity(2 * r, 2 * r)).norm();
    if identity_error.is_nan() || identity_error > 1e-8 {
        return Err(format!(
            "eigenvector basis is ill-conditioned: |V V^-1 - I| = {identity_error:e}"
        ));
    }
    let t = linv.adjoint() * &phi;
    let inv_omega =
        DMatrix::from_diagonal(&DVector::from_fn(r, |i, _| C64::new(1.0 / omega[i], 0.0)));
    let vq = &t * &inv_omega * v.rows(0, r);
    let b = w.columns(r, r) * phi.adjoint() * &linv;
    Ok(Decomposition {
        lambda: values.iter().copied().collect(),
        vq,
        b,
        flexibility,
        undamped,
    })
}

/// The complex eigenproblem of a wave uses the undamped modes up to this multiple of the
/// cutoff of the modes kept, augmented by the attachment vectors of the damped dofs
/// ([`decompose`]; docs/track.md, section 3.3: the kept modes do not change between 1.5 and
/// 4).
pub(crate) const BASIS_FACTOR: f64 = 1.5;

/// Largest shape table (complex entries, elements x 4 x kept modes): 32 MB per table. The
/// validated parameter ranges stay below it with the default cutoff; a large cutoff with
/// many sleepers and elements is refused rather than allocated.
pub(crate) const MAX_SHAPE_ENTRIES: usize = 1 << 21;

/// One wave of the ring and its modes.
#[derive(Debug, Clone)]
pub(crate) struct Wave {
    /// Wave index m and wavenumber per bay mu = 2 pi m / N.
    pub m: usize,
    pub mu: f64,
    /// 1 for m = 0 and m = N/2, else 2 (the conjugate wave N - m folded in).
    pub weight: f64,
    pub mass: DMatrix<C64>,
    pub stiffness: DMatrix<C64>,
    pub modes: Decomposition,
    /// The modes of this wave that are kept (indices into `modes`).
    pub kept: Vec<usize>,
    /// Index of the first kept mode in [`RailModes`]'s mode arrays.
    pub first: usize,
}

/// The exponential and the first-order-hold weights of one mode over a step `h`:
/// `(e^z, h (phi_1 - phi_2), h phi_2)`, `z = lambda h` (module documentation).
fn hold_coefficients(lambda: C64, h: f64) -> (C64, C64, C64) {
    let z = lambda * h;
    let (e, phi1, phi2) = if z.norm() < 0.5 {
        // Series, free of the cancellation in (e^z - 1 - z) / z^2.
        let mut term = C64::new(1.0, 0.0); // z^k / k!
        let mut phi1 = C64::new(0.0, 0.0);
        let mut phi2 = C64::new(0.0, 0.0);
        let mut fact1 = 1.0; // (k+1)! / k!
        let mut fact2 = 2.0; // (k+2)! / k!
        for k in 0..24 {
            phi1 += term / fact1;
            phi2 += term / fact2;
            let kf = k as f64;
            term = term * z / (kf + 1.0);
            fact1 = kf + 2.0;
            fact2 = (kf + 2.0) * (kf + 3.0);
        }
        (C64::new(1.0, 0.0) + z * phi1, phi1, phi2)
    } else {
        let e = z.exp();
        let one = C64::new(1.0, 0.0);
        (e, (e - one) / z, (e - one - z) / (z * z))
    };
    (e, (phi1 - phi2) * h, phi2 * h)
}

/// Which quantity of a bay an output reads.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Probe {
    /// The rail at a point of the bay.
    Rail(Point),
    /// The sleeper (its dof).
    Sleeper,
}

/// Complex numbers as two arrays (real and imaginary parts): the stepping loops run over
/// plain `f64` slices, which the compiler vectorises.
#[derive(Debug, Clone, Default)]
struct Split {
    re: Vec<f64>,
    im: Vec<f64>,
}

impl Split {
    fn zeros(n: usize) -> Self {
        Self {
            re: vec![0.0; n],
            im: vec![0.0; n],
        }
    }

    #[inline(always)]
    fn get(&self, i: usize) -> C64 {
        C64::new(self.re[i], self.im[i])
    }

    #[inline(always)]
    fn set(&mut self, i: usize, z: C64) {
        self.re[i] = z.re;
        self.im[i] = z.im;
    }

    /// The four columns (coupling dofs) of element `e` of a shape table laid out
    /// `[(e * 4 + a) * modes + p]`: real parts, imaginary parts.
    #[inline(always)]
    fn element_columns(&self, e: usize, modes: usize) -> ([&[f64]; 4], [&[f64]; 4]) {
        let re = &self.re[e * 4 * modes..(e + 1) * 4 * modes];
        let im = &self.im[e * 4 * modes..(e + 1) * 4 * modes];
        (split4(re, modes), split4(im, modes))
    }
}

/// `v` (of length `4 n`) as four slices of `n`.
#[inline(always)]
fn split4(v: &[f64], n: usize) -> [&[f64]; 4] {
    let (c0, rest) = v.split_at(n);
    let (c1, rest) = rest.split_at(n);
    let (c2, c3) = rest.split_at(n);
    [c0, c1, c2, c3]
}

/// The kept modes of one part of the track, their shape tables and state.
#[derive(Debug, Clone)]
pub(crate) struct RailModes {
    pub bay: Bay,
    /// Number of bays of the ring, N.
    pub ring: usize,
    pub waves: Vec<Wave>,
    static_correction: bool,
    /// `e^{2 pi i k / N}`, k = 0..N.
    phases: Vec<C64>,
    /// Per kept mode: eigenvalue (also as two arrays, for the stepping's loops) and wave
    /// index m.
    lambda: Vec<C64>,
    lambda_split: Split,
    wave_index: Vec<i64>,
    /// Output shapes `c` and input shapes `b` on the coupling dofs,
    /// `[(element * 4 + a) * modes + p]`.
    out_shape: Split,
    in_shape: Split,
    /// Sleeper displacement per mode (weight folded in).
    sleeper_out: Vec<C64>,
    /// Exact static flexibility between the finite element's dofs, per element
    /// (`sum_m (w/N) Re[p_a K(mu)^-1 conj(p_b)]`), and the kept modes' static flexibility
    /// between the coupling dofs, per element: the static correction at a point is the
    /// first (plus the element's own flexibility) minus the second.
    exact_element: Vec<[[f64; 4]; 4]>,
    modal_static_element: Vec<[[f64; 4]; 4]>,
    /// `Re sum_kept c b` between the coupling dofs, per element: the dropped modes'
    /// quasi-static velocity per force (see [`RailModes::residual`]).
    instant_element: Vec<[[f64; 4]; 4]>,
    /// Modal state in the wheel's frame and the modal force at the last step's end.
    eta: Split,
    g_prev: Split,
    /// Force at the last step's end and the one before, N (upward on the rail).
    force: f64,
    force_prev: f64,
    /// The step the coefficients below are for, s (0 = none yet).
    h: f64,
    decay: Split,
    gamma0: Split,
    gamma1: Split,
    /// Step compliance of the kept modes on the coupling dofs, per element
    /// (`Re sum c h phi_2 b`), and the same for the velocity (`Re sum c lambda h phi_2 b`):
    /// the end force's part of the rail's modal displacement and velocity there.
    dynamic_element: Vec<[[f64; 4]; 4]>,
    dynamic_velocity_element: Vec<[[f64; 4]; 4]>,
    /// Prepared step: propagated modal state and the point; scratch for the frame turn.
    pending_y: Split,
    pending_g: Split,
    scratch: Split,
    pending_point: Option<Point>,
    /// Scratch of [`Self::prepare`] (the terms of the free response's modal displacement
    /// and velocity at the point, `Re c_p y_p` and `Re c_p lambda_p y_p`), and their sums.
    pending_shape: Split,
    pending_free: (f64, f64),
    /// The modal part of the rail `(displacement, velocity)` at the point of the last
    /// committed step: the prepared free response plus the end force through the step
    /// compliances (the fast form of [`Self::modal`] there; `None` after a restore or a
    /// static set).
    under: Option<(Point, f64, f64)>,
}

/// A probe at a fixed place relative to the wheels' bay (`shift` bays on, for every shift
/// below `shifts`), tabulated at set-up ([`RailModes::table`]): its output shapes per mode,
/// and its static correction ([`RailModes::residual`]) as vectors per shift and element
/// of the wheel's point, so that reading it ([`RailModes::read_table`]) is one pass over
/// the modes and three 4-term dot products.
#[derive(Debug, Clone, Default)]
pub(crate) struct ProbeTable {
    shifts: usize,
    /// Output shapes of the probe in its own bay (shift 0), per mode.
    out: Split,
    /// The output shapes with each shift's phase `e^{i mu_p shift}` folded in, for the
    /// shifts below [`FOLDED_SHIFTS`] (the nearest sleeper's: [`RailModes::read_tables`]
    /// reads them as plain arrays).
    folded: Vec<Split>,
    /// Per `shift * elements + element`: the exact static flexibility against
    /// [`Point::weights`], the kept modes' static flexibility and the instant term against
    /// [`Point::coupling`].
    exact: Vec<[f64; 4]>,
    modal_static: Vec<[f64; 4]>,
    instant: Vec<[f64; 4]>,
}

/// Shifts of a [`ProbeTable`] whose output shapes are kept with their phase folded in: the
/// nearest sleeper is the one at the start or the end of the wheels' bay, read after every
/// step. (Every shift would cost the ring's length times the modes per table.)
const FOLDED_SHIFTS: usize = 2;

/// `M` sums `sum_q term(q)[k]`, `q < n`, in one pass (the terms of a mode share their
/// loads), each in four partial sums (term q into sum q mod 4) in the order of `q`:
/// independent lanes the compiler may keep in vector registers.
#[inline(always)]
fn lane_sums_of<const M: usize>(n: usize, term: impl Fn(usize) -> [f64; M]) -> [[f64; 4]; M] {
    #[inline(always)]
    fn add<const M: usize>(acc: &mut [[f64; 4]; M], lane: usize, t: [f64; M]) {
        for (a, t) in acc.iter_mut().zip(t) {
            a[lane] += t;
        }
    }
    let mut acc = [[0.0; 4]; M];
    let full = n - n % 4;
    for q in (0..full).step_by(4) {
        for lane in 0..4 {
            add(&mut acc, lane, term(q + lane));
        }
    }
    for lane in 0..n - full {
        add(&mut acc, lane, term(full + lane));
    }
    acc
}

fn dot4(u: &[f64; 4], w: &[f64; 4]) -> f64 {
    u[0] * w[0] + u[1] * w[1] + u[2] * w[2] + u[3] * w[3]
}

fn quadratic(m: &[[f64; 4]; 4], w: &[f64; 4]) -> f64 {
    let mut s = 0.0;
    for a in 0..4 {
        for b in 0..4 {
            s += w[a] * m[a][b] * w[b];
        }
    }
    s
}

fn bilinear(m: &[[f64; 4]; 4], u: &[f64; 4], w: &[f64; 4]) -> f64 {
    let mut s = 0.0;
    for a in 0..4 {
        for b in 0..4 {
            s += u[a] * m[a][b] * w[b];
        }
    }
    s
}

fn symmetrised(m: [[f64; 4]; 4]) -> [[f64; 4]; 4] {
    let mut s = m;
    for (a, row) in s.iter_mut().enumerate() {
        for (b, value) in row.iter_mut().enumerate() {
            *value = 0.5 * (m[a][b] + m[b][a]);
        }
    }
    s
}

impl RailModes {
    /// Modes of `bay` on a ring of `ring` bays, keeping those with `|lambda| <= cutoff`
    /// (rad/s).
    pub fn new(
        bay: Bay,
        ring: usize,
        cutoff: f64,
        static_correction: bool,
    ) -> Result<Self, String> {
        let mut waves = Vec::with_capacity(ring / 2 + 1);
        let mut first = 0;
        for m in 0..=ring / 2 {
            let mu = std::f64::consts::TAU * m as f64 / ring as f64;
            let weight = if m == 0 || 2 * m == ring { 1.0 } else { 2.0 };
            let (mass, damping, stiffness) = bay.matrices(mu);
            let modes = decompose(&mass, &damping, &stiffness, BASIS_FACTOR * cutoff)
                .map_err(|e| format!("wave {m} of {ring}: {e}"))?;
            let kept: Vec<usize> = (0..modes.lambda.len())
                .filter(|&p| modes.lambda[p].norm() <= cutoff)
                .collect();
            let count = kept.len();
            waves.push(Wave {
                m,
                mu,
                weight,
                mass,
                stiffness,
                modes,
                kept,
                first,
            });
            first += count;
        }
        let modes = first;
        let elements = bay.elements();
        if elements * 4 * modes > MAX_SHAPE_ENTRIES {
            return Err(format!(
                "{modes} modes kept on {elements} elements exceed the shape tables' limit \
                 ({MAX_SHAPE_ENTRIES} entries): lower the cutoff, the sleepers or the elements"
            ));
        }
        let phases = (0..ring)
            .map(|k| C64::from_polar(1.0, std::f64::consts::TAU * k as f64 / ring as f64))
            .collect();
        let mut lambda = Vec::with_capacity(modes);
        let mut wave_index = Vec::with_capacity(modes);
        let mut out_shape = Split::zeros(elements * 4 * modes);
        let mut in_shape = Split::zeros(elements * 4 * modes);
        let mut sleeper_out = vec![C64::new(0.0, 0.0); modes];
        let inv_ring = 1.0 / ring as f64;
        for wave in &waves {
            let next = C64::from_polar(1.0, wave.mu);
            for (i, &p) in wave.kept.iter().enumerate() {
                let q = wave.first + i;
                lambda.push(wave.modes.lambda[p]);
                wave_index.push(wave.m as i64);
                for e in 0..elements {
                    for a in 0..4 {
                        let (dof, wraps) = bay.coupling_dof(e, a);
                        let phase = if wraps { next } else { C64::new(1.0, 0.0) };
                        let idx = (e * 4 + a) * modes + q;
                        out_shape.set(idx, phase * wave.modes.vq[(dof, p)] * wave.weight);
                        in_shape.set(idx, phase.conj() * wave.modes.b[(p, dof)] * inv_ring);
                    }
                }
                if let Some(s) = bay.sleeper_dof() {
                    sleeper_out[q] = wave.modes.vq[(s, p)] * wave.weight;
                }
            }
        }
        let mut lambda_split = Split::zeros(modes);
        for (q, l) in lambda.iter().enumerate() {
            lambda_split.set(q, *l);
        }
        let mut this = Self {
            bay,
            ring,
            waves,
            static_correction,
            phases,
            lambda,
            lambda_split,
            wave_index,
            out_shape,
            in_shape,
            sleeper_out,
            exact_element: vec![[[0.0; 4]; 4]; elements],
            modal_static_element: vec![[[0.0; 4]; 4]; elements],
            instant_element: vec![[[0.0; 4]; 4]; elements],
            eta: Split::zeros(modes),
            g_prev: Split::zeros(modes),
            force: 0.0,
            force_prev: 0.0,
            h: 0.0,
            decay: Split::zeros(modes),
            gamma0: Split::zeros(modes),
            gamma1: Split::zeros(modes),
            dynamic_element: vec![[[0.0; 4]; 4]; elements],
            dynamic_velocity_element: vec![[[0.0; 4]; 4]; elements],
            pending_y: Split::zeros(modes),
            pending_g: Split::zeros(modes),
            scratch: Split::zeros(modes),
            pending_point: None,
            pending_shape: Split::zeros(modes),
            pending_free: (0.0, 0.0),
            under: None,
        };
        for e in 0..elements {
            let mut exact = [[0.0; 4]; 4];
            let mut modal = [[0.0; 4]; 4];
            let mut instant = [[0.0; 4]; 4];
            for a in 0..4 {
                for b in 0..4 {
                    let (ia, wa) = this.bay.element_dof(e, a);
                    let (ib, wb) = this.bay.element_dof(e, b);
                    exact[a][b] = this.exact_between(0, ia, wa, ib, wb);
                    for q in 0..modes {
                        let cb = this.out_shape.get((e * 4 + a) * modes + q)
                            * this.in_shape.get((e * 4 + b) * modes + q);
                        modal[a][b] -= (cb / this.lambda[q]).re;
                        instant[a][b] += cb.re;
                    }
                }
            }
            this.exact_element[e] = symmetrised(exact);
            this.modal_static_element[e] = symmetrised(modal);
            this.instant_element[e] = symmetrised(instant);
        }
        Ok(this)
    }

    /// Tabulates `probe` for the shifts `0..shifts` ([`ProbeTable`]): the terms of
    /// [`Self::residual`] summed per wave first (the shift's phase is one per wave).
    pub fn table(&self, probe: &Probe, shifts: usize) -> ProbeTable {
        let modes = self.mode_count();
        let elements = self.bay.elements();
        let mut out = Split::zeros(modes);
        for q in 0..modes {
            out.set(q, self.output(0, probe, q));
        }
        let zero = C64::new(0.0, 0.0);
        // Per element, dof and wave: sum over the wave's modes of c b / lambda and c b.
        let waves = self.waves.len();
        let per_wave: Vec<[(C64, C64); 4]> = (0..elements * waves)
            .map(|row| {
                let (e, wave) = (row / waves, &self.waves[row % waves]);
                std::array::from_fn(|a| {
                    let (mut modal, mut instant) = (zero, zero);
                    for q in wave.first..wave.first + wave.kept.len() {
                        let cb = out.get(q) * self.in_shape.get((e * 4 + a) * modes + q);
                        modal += cb / self.lambda[q];
                        instant += cb;
                    }
                    (modal, instant)
                })
            })
            .collect();
        let folded = (0..shifts.min(FOLDED_SHIFTS))
            .map(|shift| {
                let mut shapes = Split::zeros(modes);
                for q in 0..modes {
                    shapes.set(q, self.output(shift as i64, probe, q));
                }
                shapes
            })
            .collect();
        let mut t = ProbeTable {
            shifts,
            out,
            folded,
            exact: vec![[0.0; 4]; shifts * elements],
            modal_static: vec![[0.0; 4]; shifts * elements],
            instant: vec![[0.0; 4]; shifts * elements],
        };
        for shift in 0..shifts {
            for e in 0..elements {
                let row = shift * elements + e;
                for a in 0..4 {
                    let (ib, wb) = self.bay.element_dof(e, a);
                    t.exact[row][a] = self.exact_to_probe(shift as i64, probe, ib, wb);
                    let (mut modal, mut instant) = (0.0, 0.0);
                    for (wave, sums) in self.waves.iter().zip(&per_wave[e * waves..]) {
                        let phase = self.phase(wave.m as i64 * shift as i64);
                        let (m, i) = sums[a];
                        modal -= (phase * m).re;
                        instant += (phase * i).re;
                    }
                    t.modal_static[row][a] = modal;
                    t.instant[row][a] = instant;
                }
            }
        }
        t
    }

    /// [`Self::probe`] of tabulated probes `shift` bays on (`shift` below every table's
    /// shifts, else `None`), in one pass over the modes: the fast form for the outputs
    /// (`tests/model_track.rs` holds it equal to [`Self::probe`]).
    pub fn read_tables<const K: usize>(
        &self,
        tables: [&ProbeTable; K],
        shift: usize,
        at: &Point,
    ) -> Option<[(f64, f64); K]> {
        if tables.iter().any(|t| shift >= t.shifts) {
            return None;
        }
        let (er, ei) = (&self.eta.re, &self.eta.im);
        let mut sums = [(0.0, 0.0); K];
        if tables.iter().all(|t| shift < t.folded.len()) {
            // The phases folded in: `c eta` and `c lambda eta` over plain arrays, in four
            // lanes (the compiler vectorises them).
            let n = self.mode_count();
            let (er, ei) = (&er[..n], &ei[..n]);
            let (lr, li) = (&self.lambda_split.re[..n], &self.lambda_split.im[..n]);
            let total = |a: [f64; 4]| (a[0] + a[1]) + (a[2] + a[3]);
            for (t, sum) in tables.iter().zip(sums.iter_mut()) {
                let shapes = &t.folded[shift];
                let (cr, ci) = (&shapes.re[..n], &shapes.im[..n]);
                let [d, v] = lane_sums_of(n, |q| {
                    let (yr, yi) = (cr[q] * er[q] - ci[q] * ei[q], cr[q] * ei[q] + ci[q] * er[q]);
                    [yr, yr * lr[q] - yi * li[q]]
                });
                *sum = (total(d), total(v));
            }
        } else {
            self.read_tables_phased(&tables, shift, &mut sums);
        }
        let row = shift * self.bay.elements() + at.element;
        Some(std::array::from_fn(|k| {
            let t = tables[k];
            let residual = if self.static_correction {
                (
                    dot4(&t.exact[row], &at.weights) - dot4(&t.modal_static[row], &at.coupling),
                    dot4(&t.instant[row], &at.coupling),
                )
            } else {
                (0.0, 0.0)
            };
            self.corrected(sums[k], residual)
        }))
    }

    /// The modal sums of [`Self::read_tables`] for a shift without folded shapes: the phase
    /// per wave applied to each mode's output shape.
    fn read_tables_phased<const K: usize>(
        &self,
        tables: &[&ProbeTable; K],
        shift: usize,
        sums: &mut [(f64, f64); K],
    ) {
        let (er, ei) = (&self.eta.re, &self.eta.im);
        for wave in &self.waves {
            let phase = self.phase(wave.m as i64 * shift as i64);
            for q in wave.first..wave.first + wave.kept.len() {
                let l = self.lambda[q];
                for (t, (d, v)) in tables.iter().zip(sums.iter_mut()) {
                    let c = t.out.get(q) * phase;
                    let (yr, yi) = (c.re * er[q] - c.im * ei[q], c.re * ei[q] + c.im * er[q]);
                    *d += yr;
                    *v += yr * l.re - yi * l.im;
                }
            }
        }
    }

    /// Number of kept (complex) modes.
    pub fn mode_count(&self) -> usize {
        self.lambda.len()
    }

    /// Exact static flexibility from bay dof `ib` (in the next bay if `wb`) of the wheel's
    /// bay to dof `ia` (next bay if `wa`) of the bay `shift` bays on:
    /// `sum_m (w/N) Re[e^{i mu hops} K(mu)^-1_(ia, ib)]`, m/N.
    fn exact_between(&self, shift: i64, ia: usize, wa: bool, ib: usize, wb: bool) -> f64 {
        let mut sum = 0.0;
        let hops = shift + i64::from(wa) - i64::from(wb);
        for wave in &self.waves {
            let phase = self.phase(wave.m as i64 * hops);
            sum += wave.weight * (phase * wave.modes.flexibility[(ia, ib)]).re;
        }
        sum / self.ring as f64
    }

    #[inline(always)]
    fn phase(&self, k: i64) -> C64 {
        self.phases[k.rem_euclid(self.ring as i64) as usize]
    }

    /// Sets the step `h` (s) for [`Self::prepare`]; recomputes the coefficients only when it
    /// changes.
    pub fn set_step(&mut self, h: f64) {
        if h == self.h {
            return;
        }
        self.h = h;
        let modes = self.mode_count();
        for q in 0..modes {
            let (e, g0, g1) = hold_coefficients(self.lambda[q], h);
            self.decay.set(q, e);
            self.gamma0.set(q, g0);
            self.gamma1.set(q, g1);
        }
        for e in 0..self.bay.elements() {
            let mut d = [[0.0; 4]; 4];
            let mut dv = [[0.0; 4]; 4];
            for a in 0..4 {
                for b in 0..4 {
                    for q in 0..modes {
                        let c = self.out_shape.get((e * 4 + a) * modes + q);
                        let bq = self.in_shape.get((e * 4 + b) * modes + q);
                        let cgb = c * self.gamma1.get(q) * bq;
                        d[a][b] += cgb.re;
                        dv[a][b] += (cgb * self.lambda[q]).re;
                    }
                }
            }
            self.dynamic_element[e] = symmetrised(d);
            self.dynamic_velocity_element[e] = symmetrised(dv);
        }
    }

    /// `(c_p, b_p)` at a point, per mode (two 4-term sums on the coupling dofs).
    #[inline(always)]
    fn shapes(&self, point: &Point, q: usize) -> (C64, C64) {
        let modes = self.mode_count();
        let base = point.element * 4 * modes + q;
        let mut c = C64::new(0.0, 0.0);
        let mut b = C64::new(0.0, 0.0);
        for a in 0..4 {
            let w = point.coupling[a];
            c += self.out_shape.get(base + a * modes) * w;
            b += self.in_shape.get(base + a * modes) * w;
        }
        (c, b)
    }

    /// The state of static equilibrium under the force `f` (N, upward on the rail) at
    /// `point` of the wheel's bay: `eta~_p = -b_p f / lambda_p`.
    pub fn set_static(&mut self, point: &Point, f: f64) {
        for q in 0..self.mode_count() {
            let (_, b) = self.shapes(point, q);
            self.g_prev.set(q, b * f);
            self.eta.set(q, -b * f / self.lambda[q]);
        }
        self.force = f;
        self.force_prev = f;
        self.pending_point = None;
        self.under = None;
    }

    /// Prepares a step of the set length to `point`, `shift` bays on from the current
    /// frame: returns `(w_0, G)` with the rail displacement at `point` at the step's end
    /// `w = w_0 + G f` for the end force `f` (upward on the rail). Changes no state.
    pub fn prepare(&mut self, shift: i64, point: &Point) -> (f64, f64) {
        let modes = self.mode_count();
        if shift != 0 {
            // Into the new bay's frame: the modal state turns by e^{i mu shift} (rare: once
            // per sleeper passed); the loop below then propagates the turned state.
            for q in 0..modes {
                let p = self.phase(self.wave_index[q] * shift);
                self.pending_y.set(q, self.eta.get(q) * p);
                self.pending_g.set(q, self.g_prev.get(q) * p);
            }
        }
        let (xr, xi, gr, gi) = if shift != 0 {
            (
                &self.pending_y.re,
                &self.pending_y.im,
                &self.pending_g.re,
                &self.pending_g.im,
            )
        } else {
            (&self.eta.re, &self.eta.im, &self.g_prev.re, &self.g_prev.im)
        };
        let w = point.coupling;
        let ([o0r, o1r, o2r, o3r], [o0i, o1i, o2i, o3i]) =
            self.out_shape.element_columns(point.element, modes);
        let n = modes;
        let (xr, xi, gr, gi) = (&xr[..n], &xi[..n], &gr[..n], &gi[..n]);
        let (er, ei) = (&self.decay.re[..n], &self.decay.im[..n]);
        let (g0r, g0i) = (&self.gamma0.re[..n], &self.gamma0.im[..n]);
        let (yr_out, yi_out) = (&mut self.scratch.re[..n], &mut self.scratch.im[..n]);
        let (p_out, pv_out) = (
            &mut self.pending_shape.re[..n],
            &mut self.pending_shape.im[..n],
        );
        let (lr, li) = (&self.lambda_split.re[..n], &self.lambda_split.im[..n]);
        let [o0r, o1r, o2r, o3r] = [o0r, o1r, o2r, o3r].map(|o| &o[..n]);
        let [o0i, o1i, o2i, o3i] = [o0i, o1i, o2i, o3i].map(|o| &o[..n]);
        // Propagate and store the state, and the output shapes `c` at the point: element by
        // element, free of bounds checks (the slices are cut to the mode count), which the
        // compiler vectorises.
        for q in 0..n {
            yr_out[q] = er[q] * xr[q] - ei[q] * xi[q] + g0r[q] * gr[q] - g0i[q] * gi[q];
            yi_out[q] = er[q] * xi[q] + ei[q] * xr[q] + g0r[q] * gi[q] + g0i[q] * gr[q];
        }
        // (A loop of its own: fewer streams each keep their pointers in registers.) The
        // terms of `Re sum c y` and `Re sum c lambda y`, element-wise too.
        for q in 0..n {
            let cr = w[0] * o0r[q] + w[1] * o1r[q] + w[2] * o2r[q] + w[3] * o3r[q];
            let ci = w[0] * o0i[q] + w[1] * o1i[q] + w[2] * o2i[q] + w[3] * o3i[q];
            let (pr, pi) = (
                cr * yr_out[q] - ci * yi_out[q],
                cr * yi_out[q] + ci * yr_out[q],
            );
            p_out[q] = pr;
            pv_out[q] = pr * lr[q] - pi * li[q];
        }
        // Then the sums, in four partial sums each (mode q into sum q mod 4).
        let (p, pv) = (&*p_out, &*pv_out);
        let [acc, acc_v] = lane_sums_of(n, |q| [p[q], pv[q]]);
        std::mem::swap(&mut self.scratch, &mut self.pending_y);
        let total = |a: [f64; 4]| (a[0] + a[1]) + (a[2] + a[3]);
        let free = total(acc);
        self.pending_free = (free, total(acc_v));
        self.pending_point = Some(*point);
        let compliance =
            self.residual_at(point) + quadratic(&self.dynamic_element[point.element], &w);
        (free, compliance)
    }

    /// Completes the prepared step with the end force `f` (N, upward on the rail).
    pub fn commit(&mut self, f: f64) {
        let Some(point) = self.pending_point.take() else {
            return;
        };
        let modes = self.mode_count();
        let w = point.coupling.map(|x| x * f);
        let ([i0r, i1r, i2r, i3r], [i0i, i1i, i2i, i3i]) =
            self.in_shape.element_columns(point.element, modes);
        let n = modes;
        let [i0r, i1r, i2r, i3r] = [i0r, i1r, i2r, i3r].map(|c| &c[..n]);
        let [i0i, i1i, i2i, i3i] = [i0i, i1i, i2i, i3i].map(|c| &c[..n]);
        let (g1r, g1i) = (&self.gamma1.re[..n], &self.gamma1.im[..n]);
        let (yr, yi) = (&self.pending_y.re[..n], &self.pending_y.im[..n]);
        let (xr, xi) = (&mut self.eta.re[..n], &mut self.eta.im[..n]);
        let (gr, gi) = (&mut self.g_prev.re[..n], &mut self.g_prev.im[..n]);
        for q in 0..n {
            let br = w[0] * i0r[q] + w[1] * i1r[q] + w[2] * i2r[q] + w[3] * i3r[q];
            let bi = w[0] * i0i[q] + w[1] * i1i[q] + w[2] * i2i[q] + w[3] * i3i[q];
            xr[q] = yr[q] + g1r[q] * br - g1i[q] * bi;
            xi[q] = yi[q] + g1r[q] * bi + g1i[q] * br;
            gr[q] = br;
            gi[q] = bi;
        }
        // The rail at the point, `c eta` and `c lambda eta` (the fast form of `modal`
        // there, for the outputs): the free response's plus the end force's, which is
        // `Re sum c h phi_2 b f` (and with `lambda`) through the coupling interpolation.
        let (d, v) = self.pending_free;
        let e = point.element;
        let c = &point.coupling;
        self.under = Some((
            point,
            d + f * quadratic(&self.dynamic_element[e], c),
            v + f * quadratic(&self.dynamic_velocity_element[e], c),
        ));
        self.force_prev = self.force;
        self.force = f;
    }

    /// Length of the state written by [`Self::write_state`]: the modal state and the last
    /// modal forces (re, im), the last two forces and the step.
    pub fn state_len(&self) -> usize {
        4 * self.mode_count() + 3
    }

    /// Writes the state that stepping changes into `out` (`state_len` words); with the
    /// modes (fixed by the parameters) it is all a restore needs. No pending step.
    pub fn write_state(&self, out: &mut [f64]) {
        let m = self.mode_count();
        out[..m].copy_from_slice(&self.eta.re);
        out[m..2 * m].copy_from_slice(&self.eta.im);
        out[2 * m..3 * m].copy_from_slice(&self.g_prev.re);
        out[3 * m..4 * m].copy_from_slice(&self.g_prev.im);
        out[4 * m] = self.force;
        out[4 * m + 1] = self.force_prev;
        out[4 * m + 2] = self.h;
    }

    /// Inverse of [`Self::write_state`]; drops a prepared step. The step coefficients are
    /// recomputed only when the saved step differs from the current one.
    pub fn read_state(&mut self, input: &[f64]) {
        let m = self.mode_count();
        self.eta.re.copy_from_slice(&input[..m]);
        self.eta.im.copy_from_slice(&input[m..2 * m]);
        self.g_prev.re.copy_from_slice(&input[2 * m..3 * m]);
        self.g_prev.im.copy_from_slice(&input[3 * m..4 * m]);
        self.force = input[4 * m];
        self.force_prev = input[4 * m + 1];
        let h = input[4 * m + 2];
        if h > 0.0 {
            self.set_step(h);
        } else {
            self.h = h;
        }
        self.pending_point = None;
        self.under = None;
    }

    /// Force at the last step's end, N (upward on the rail), and its rate over that step,
    /// N/s (0 before the first step).
    pub fn force_and_rate(&self) -> (f64, f64) {
        let rate = if self.h > 0.0 {
            (self.force - self.force_prev) / self.h
        } else {
            0.0
        };
        (self.force, rate)
    }

    /// Output shape of mode `q` for a probe `shift` bays after the wheel's.
    #[inline]
    fn output(&self, shift: i64, probe: &Probe, q: usize) -> C64 {
        let c = match probe {
            Probe::Rail(point) => self.shapes(point, q).0,
            Probe::Sleeper => self.sleeper_out[q],
        };
        if shift != 0 {
            c * self.phase(self.wave_index[q] * shift)
        } else {
            c
        }
    }

    /// Modal part of a probe `shift` bays after the wheel's: `(displacement, velocity)`.
    pub fn modal(&self, shift: i64, probe: &Probe) -> (f64, f64) {
        let mut d = 0.0;
        let mut v = 0.0;
        for q in 0..self.mode_count() {
            let y = self.output(shift, probe, q) * self.eta.get(q);
            d += y.re;
            v += (y * self.lambda[q]).re;
        }
        (d, v)
    }

    /// Modal part of the rail slope dw/dx at a point of the wheel's bay, 1 (m/m).
    pub fn modal_slope(&self, point: &Point) -> f64 {
        let slope_point = Point {
            coupling: point.coupling_slope,
            ..*point
        };
        self.modal(0, &Probe::Rail(slope_point)).0
    }

    /// Static correction from the wheel's point `at` to a probe `shift` bays on:
    /// `(R, V)`, the dropped modes' displacement per force, m/N (the exact static
    /// flexibility minus the kept modes'; the element's own flexibility is not included: it
    /// matters only within the wheel's element), and their velocity per force, m/(N s).
    ///
    /// A dropped mode follows the force quasi-statically, `eta~_p = -b_p f / lambda_p`, so
    /// its velocity `lambda_p c_p eta~_p` is `-c_p b_p f`; since all the modes together do
    /// not move under a force at once (`sum_all c_p b_p = 0`), the dropped modes' velocity is
    /// `V f` with `V = Re sum_kept c_p b_p`, plus `R df/dt` as the force changes.
    pub fn residual(&self, shift: i64, probe: &Probe, at: &Point) -> (f64, f64) {
        if !self.static_correction {
            return (0.0, 0.0);
        }
        let mut exact = 0.0;
        for b in 0..4 {
            if at.weights[b] == 0.0 {
                continue;
            }
            let (ib, wb) = self.bay.element_dof(at.element, b);
            exact += at.weights[b] * self.exact_to_probe(shift, probe, ib, wb);
        }
        let mut modal = 0.0;
        let mut instant = 0.0;
        for q in 0..self.mode_count() {
            let (_, b) = self.shapes(at, q);
            let cb = self.output(shift, probe, q) * b;
            modal -= (cb / self.lambda[q]).re;
            instant += cb.re;
        }
        (exact - modal, instant)
    }

    /// Exact static flexibility from bay dof `ib` (next bay if `wb`) of the wheel's bay to
    /// a probe `shift` bays on, m/N.
    fn exact_to_probe(&self, shift: i64, probe: &Probe, ib: usize, wb: bool) -> f64 {
        match probe {
            Probe::Rail(p) => (0..4)
                .filter(|&a| p.weights[a] != 0.0)
                .map(|a| {
                    let (ia, wa) = self.bay.element_dof(p.element, a);
                    p.weights[a] * self.exact_between(shift, ia, wa, ib, wb)
                })
                .sum(),
            Probe::Sleeper => self
                .bay
                .sleeper_dof()
                .map_or(0.0, |s| self.exact_between(shift, s, false, ib, wb)),
        }
    }

    /// A probe `shift` bays after the wheel's bay (the wheel's force at `at`):
    /// `(displacement, velocity)` of the kept modes plus the static correction under the
    /// current force and its rate.
    pub fn probe(&self, shift: i64, probe: &Probe, at: &Point) -> (f64, f64) {
        self.corrected(self.modal(shift, probe), self.residual(shift, probe, at))
    }

    /// `(d + R f, v + R f' + V f)` of a probe's modal part `(d, v)` and its static
    /// correction `(R, V)` ([`Self::residual`]).
    fn corrected(&self, (d, v): (f64, f64), (r, instant): (f64, f64)) -> (f64, f64) {
        let (f, rate) = self.force_and_rate();
        (d + r * f, v + r * rate + instant * f)
    }

    /// [`Self::modal`] of the rail at the wheel's point `at`: the sums of the last commit's
    /// pass when it was at `at`, else a pass over the modes.
    pub fn modal_under(&self, at: &Point) -> (f64, f64) {
        match self.under {
            Some((point, d, v)) if point == *at => (d, v),
            _ => self.modal(0, &Probe::Rail(*at)),
        }
    }

    /// The dropped modes' velocity per force at the wheel's point ([`Self::residual`]),
    /// m/(N s).
    pub fn velocity_correction_at(&self, at: &Point) -> f64 {
        if !self.static_correction {
            return 0.0;
        }
        quadratic(&self.instant_element[at.element], &at.coupling)
    }

    /// Static correction on the diagonal at the wheel's point, m/N: the exact static
    /// flexibility there (the finite element's plus the element's own) minus the kept modes'
    /// static flexibility through the coupling interpolation. Both are smooth along the
    /// rail, and so is their difference.
    pub fn residual_at(&self, at: &Point) -> f64 {
        if !self.static_correction {
            return 0.0;
        }
        quadratic(&self.exact_element[at.element], &at.weights) + at.local_flexibility
            - quadratic(&self.modal_static_element[at.element], &at.coupling)
    }

    /// Slope of the static correction's displacement under the wheel for a unit force
    /// there: half the derivative of [`Self::residual_at`] along the rail (the flexibility
    /// is symmetric in load and observation point), 1/N.
    pub fn residual_slope_at(&self, at: &Point) -> f64 {
        if !self.static_correction {
            return 0.0;
        }
        bilinear(
            &self.exact_element[at.element],
            &at.slope_weights,
            &at.weights,
        ) + 0.5 * at.local_flexibility_slope
            - bilinear(
                &self.modal_static_element[at.element],
                &at.coupling_slope,
                &at.coupling,
            )
    }

    /// Static flexibility at `at` (exact, all modes), m/N: what the track deflects under a
    /// unit force there at rest.
    pub fn static_flexibility(&self, at: &Point) -> f64 {
        quadratic(&self.exact_element[at.element], &at.weights) + at.local_flexibility
    }

    /// The finite element's interpolation row at a point: (dof, weight with the wrap
    /// phase).
    fn row(&self, at: &Point, next: C64) -> Vec<(usize, C64)> {
        (0..4)
            .filter(|&a| at.weights[a] != 0.0)
            .map(|a| {
                let (dof, wraps) = self.bay.element_dof(at.element, a);
                let phase = if wraps { next } else { C64::new(1.0, 0.0) };
                (dof, phase * at.weights[a])
            })
            .collect()
    }

    /// Frequency response of the rail at `at` to a harmonic force there, from the kept
    /// modes and the static correction: displacement per force (both upward), m/N.
    pub fn frequency_response(&self, omega: f64, at: &Point) -> C64 {
        let iw = C64::new(0.0, omega);
        let mut h = C64::new(0.0, 0.0);
        for q in 0..self.mode_count() {
            let (c, b) = self.shapes(at, q);
            let cb = c * b;
            let l = self.lambda[q];
            h += (cb / (iw - l) + cb.conj() / (iw - l.conj())) * 0.5;
        }
        h + self.residual_at(at)
    }

    /// The same from the bay's matrices directly, every wave of the ring, no modes, with the
    /// force on the finite element's own interpolation:
    /// `(1/N) sum_m r_mu (K - w^2 M + i w C)^-1 r_mu^H` plus the element's own flexibility
    /// (a check of the modal one).
    pub fn direct_frequency_response(&self, omega: f64, at: &Point) -> C64 {
        let mut h = C64::new(0.0, 0.0);
        for m in 0..self.ring {
            let mu = std::f64::consts::TAU * m as f64 / self.ring as f64;
            let (mass, damping, stiffness) = self.bay.matrices(mu);
            let d =
                stiffness - mass * C64::new(omega * omega, 0.0) + damping * C64::new(0.0, omega);
            let r = self.row(at, C64::from_polar(1.0, mu));
            let mut rhs = DVector::<C64>::zeros(d.nrows());
            for &(j, rj) in &r {
                rhs[j] += rj.conj();
            }
            let Some(x) = d.lu().solve(&rhs) else {
                return C64::new(f64::NAN, f64::NAN);
            };
            for &(i, ri) in &r {
                h += ri * x[i];
            }
        }
        h / self.ring as f64 + at.local_flexibility
    }

    /// Mechanical energy of this part, J: `N sum_m w_m (Q'^H M Q' / 2 + Q^H K Q / 2)` of the
    /// kept modes (their velocity with the dropped modes' quasi-static part, see
    /// [`Self::residual`]), plus `R f^2 / 2` of the static correction `R` at `at` under the
    /// current force (a massless spring).
    pub fn energy(&self, at: &Point) -> f64 {
        let n = self.bay.dofs();
        let mut total = 0.0;
        for wave in &self.waves {
            let mut q = DVector::<C64>::zeros(n);
            let mut qd = DVector::<C64>::zeros(n);
            for (i, &p) in wave.kept.iter().enumerate() {
                let index = wave.first + i;
                let eta = self.eta.get(index);
                let col = wave.modes.vq.column(p);
                q += col * eta;
                let quasi_static = if self.static_correction {
                    self.shapes(at, index).1 * self.force
                } else {
                    C64::new(0.0, 0.0)
                };
                qd += col * (eta * wave.modes.lambda[p] + quasi_static);
            }
            let kinetic = (qd.adjoint() * &wave.mass * &qd)[(0, 0)].re;
            let potential = (q.adjoint() * &wave.stiffness * &q)[(0, 0)].re;
            total += wave.weight * 0.5 * (kinetic + potential);
        }
        total * self.ring as f64 + 0.5 * self.residual_at(at) * self.force * self.force
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::track::supports::Support;

    fn relative(a: &DMatrix<C64>, b: &DMatrix<C64>) -> f64 {
        (a - b).norm() / b.norm()
    }

    /// [`decompose`] equals the direct products of [`decompose_reference`] on the default
    /// track's bays (both parts, waves from 0 to N/2 of 32, default and other cutoffs): the
    /// undamped frequencies, the eigenvalues, each mode's residue `vq_p b_p` (free of the
    /// eigenvector's scaling) and the flexibility to 1e-10 relative.
    #[test]
    fn decomposition_equals_the_reference() {
        let in_phase = crate::model::track::supports::tests::bay(12);
        let ratio: f64 = 0.5 / 0.76;
        let anti_phase = Bay {
            support: Support {
                sleeper_mass: Some(141.0 / (2.0 * 0.76 * 0.76)),
                ballast_stiffness: in_phase.support.ballast_stiffness * ratio * ratio,
                ballast_damping: in_phase.support.ballast_damping * ratio * ratio,
                ..in_phase.support
            },
            ..in_phase.clone()
        };
        let mut compared = 0;
        let (mut worst, mut worst_kept) = (0.0f64, 0.0f64);
        for bay in [in_phase, anti_phase] {
            for m in [0usize, 1, 5, 11, 16] {
                let mu = std::f64::consts::TAU * m as f64 / 32.0;
                let (mass, damping, stiffness) = bay.matrices(mu);
                for cutoff in [2.0e3, 5.0e3, 1.2e4] {
                    let basis = BASIS_FACTOR * std::f64::consts::TAU * cutoff;
                    let fast = decompose(&mass, &damping, &stiffness, basis).unwrap();
                    let reference =
                        decompose_reference(&mass, &damping, &stiffness, basis).unwrap();
                    let case = format!("m = {m}, cutoff {cutoff} Hz");
                    let top = reference.undamped.last().unwrap();
                    for (a, b) in fast.undamped.iter().zip(&reference.undamped) {
                        assert!((a - b).abs() <= 1e-10 * top, "{case}: {a} vs {b}");
                    }
                    assert!(
                        relative(&fast.flexibility, &reference.flexibility) <= 1e-10,
                        "{case}: flexibility"
                    );
                    assert_eq!(fast.lambda.len(), reference.lambda.len(), "{case}");
                    let scale = reference
                        .lambda
                        .iter()
                        .map(|l| l.norm())
                        .fold(0.0, f64::max);
                    let residue = |d: &Decomposition, p: usize| d.vq.column(p) * d.b.row(p);
                    for (p, l) in fast.lambda.iter().enumerate() {
                        // The same mode of the reference: the nearest eigenvalue.
                        let (q, distance) = reference
                            .lambda
                            .iter()
                            .map(|r| (r - l).norm())
                            .enumerate()
                            .fold((0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
                        assert!(
                            distance <= 1e-10 * scale,
                            "{case}: lambda {l} ({distance:e})"
                        );
                        let (a, b) = (residue(&fast, p), residue(&reference, q));
                        let error = relative(&a, &b);
                        if l.norm() <= std::f64::consts::TAU * cutoff {
                            worst_kept = worst_kept.max(error);
                        }
                        worst = worst.max(error);
                        compared += 1;
                    }
                }
            }
        }
        assert!(compared > 100, "{compared} modes compared");
        eprintln!("residues: worst {worst:e}, of the kept modes {worst_kept:e}");
        assert!(
            worst_kept <= 1e-10,
            "kept modes' residues differ by {worst_kept:e}"
        );
        assert!(worst <= 1e-8, "residues differ by {worst:e}");
    }

    /// The first-order-hold weights reproduce the exact integral of a linear input, in the
    /// series and in the closed-form branch.
    #[test]
    fn hold_coefficients_integrate_linear_forcing() {
        for lambda in [
            C64::new(-3.0, 40.0),
            C64::new(-500.0, 6000.0),
            C64::new(-1.0e4, 0.0),
            C64::new(0.0, 3.0e4),
        ] {
            for h in [1e-6, 2.5e-5, 1e-4] {
                let (e, g0, g1) = hold_coefficients(lambda, h);
                // Reference: integral of e^{lambda (h - t)} (1 - t/h) and (t/h) by Simpson.
                let n = 20_000;
                let (mut r0, mut r1) = (C64::new(0.0, 0.0), C64::new(0.0, 0.0));
                for i in 0..=n {
                    let t = h * i as f64 / n as f64;
                    let w = if i == 0 || i == n {
                        1.0
                    } else if i % 2 == 1 {
                        4.0
                    } else {
                        2.0
                    };
                    let k = (lambda * (h - t)).exp() * (w * h / (3.0 * n as f64));
                    r0 += k * (1.0 - t / h);
                    r1 += k * (t / h);
                }
                assert!((e - (lambda * h).exp()).norm() < 1e-14);
                assert!(
                    (g0 - r0).norm() < 1e-9 * r0.norm(),
                    "{lambda} {h}: {g0} {r0}"
                );
                assert!(
                    (g1 - r1).norm() < 1e-9 * r1.norm(),
                    "{lambda} {h}: {g1} {r1}"
                );
            }
        }
    }
}
