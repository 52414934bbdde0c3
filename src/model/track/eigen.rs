//! Eigenvalues and eigenvectors of a small dense complex matrix.
//!
//! nalgebra gives Hermitian eigendecompositions and a real Schur form, but no eigenvectors
//! of a general complex matrix; the track's per-wavenumber state matrices (a few dozen rows,
//! non-proportional damping) need them. This is the textbook algorithm (Golub and Van Loan,
//! *Matrix Computations*, 4th ed., sections 7.4-7.5 and 7.6.4): Householder reduction to
//! upper Hessenberg form (nalgebra's [`nalgebra::linalg::Hessenberg`]), single-shift QR
//! iterations with Wilkinson shifts applied by Givens rotations down to the upper triangular
//! Schur form `A = Z T Z^H`, then the eigenvectors of `T` by back substitution, mapped by `Z`.
//! Every result is checked by its residual `|A v - lambda v|` at the call site.

use nalgebra::{Complex, DMatrix, DVector};

/// Complex double.
pub type C64 = Complex<f64>;

/// The product `a b` of complex matrices as four real products: nalgebra multiplies real
/// matrices with its blocked, vectorised kernel (matrixmultiply), complex ones entry by
/// entry, about three times slower at the track's sizes. The same sums, rounded in another
/// order.
pub fn product(a: &DMatrix<C64>, b: &DMatrix<C64>) -> DMatrix<C64> {
    let (ar, ai) = (a.map(|z| z.re), a.map(|z| z.im));
    let (br, bi) = (b.map(|z| z.re), b.map(|z| z.im));
    let mut re = &ar * &br;
    re.gemm(-1.0, &ai, &bi, 1.0);
    let mut im = &ar * &bi;
    im.gemm(1.0, &ai, &br, 1.0);
    re.zip_map(&im, C64::new)
}

/// The QR iteration did not converge, or the input was not finite.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EigenError {
    #[error("matrix has non-finite entries")]
    NonFinite,
    #[error("QR iteration did not converge after {0} iterations")]
    NoConvergence(usize),
}

/// A complex Givens rotation `G = [[c, s], [-conj(s), c]]` (c real) with
/// `G [a; b] = [r; 0]`.
#[derive(Debug, Clone, Copy)]
struct Givens {
    c: f64,
    s: C64,
}

/// `|z|` as `sqrt(re^2 + im^2)` (no libm call) where that neither overflows nor underflows,
/// else `hypot`.
#[inline]
fn modulus(z: C64) -> f64 {
    let s = z.norm_sqr();
    if s.is_finite() && s >= f64::MIN_POSITIVE {
        s.sqrt()
    } else {
        z.norm()
    }
}

/// `|re| + |im|`: the cheap modulus LAPACK's deflation tests use (`CABS1` in `zlahqr`),
/// within a factor `sqrt 2` of `|z|`.
#[inline]
fn cabs1(z: C64) -> f64 {
    z.re.abs() + z.im.abs()
}

impl Givens {
    fn new(a: C64, b: C64) -> Self {
        let nb = modulus(b);
        if nb == 0.0 {
            return Self {
                c: 1.0,
                s: C64::new(0.0, 0.0),
            };
        }
        let na = modulus(a);
        if na == 0.0 {
            return Self {
                c: 0.0,
                s: b.conj() / nb,
            };
        }
        let nu = modulus(C64::new(na, nb));
        Self {
            c: na / nu,
            s: (a / na) * b.conj() / nu,
        }
    }

    /// Rows `i`, `i+1` of `m`, columns `cols`: `m <- G m`.
    fn rows(&self, m: &mut DMatrix<C64>, i: usize, cols: std::ops::Range<usize>) {
        for j in cols {
            let (x, y) = (m[(i, j)], m[(i + 1, j)]);
            m[(i, j)] = x * self.c + self.s * y;
            m[(i + 1, j)] = -self.s.conj() * x + y * self.c;
        }
    }

    /// Columns `i`, `i+1` of `m`, rows `rows`: `m <- m G^H`.
    fn cols(&self, m: &mut DMatrix<C64>, i: usize, rows: std::ops::Range<usize>) {
        for r in rows {
            let (x, y) = (m[(r, i)], m[(r, i + 1)]);
            m[(r, i)] = x * self.c + y * self.s.conj();
            m[(r, i + 1)] = -x * self.s + y * self.c;
        }
    }
}

/// The eigenvalue of `[[a, b], [c, d]]` closer to `d` (Wilkinson's shift).
fn wilkinson_shift(a: C64, b: C64, c: C64, d: C64) -> C64 {
    let half = (a - d) * 0.5;
    let disc = (half * half + b * c).sqrt();
    let l1 = (a + d) * 0.5 + disc;
    let l2 = (a + d) * 0.5 - disc;
    if (l1 - d).norm() <= (l2 - d).norm() {
        l1
    } else {
        l2
    }
}

/// Complex Schur form `a = z t z^H` (`t` upper triangular, `z` unitary).
pub fn schur(a: &DMatrix<C64>) -> Result<(DMatrix<C64>, DMatrix<C64>), EigenError> {
    let n = a.nrows();
    assert_eq!(n, a.ncols(), "square matrix");
    if a.iter().any(|x| !(x.re.is_finite() && x.im.is_finite())) {
        return Err(EigenError::NonFinite);
    }
    if n == 0 {
        return Ok((DMatrix::zeros(0, 0), DMatrix::zeros(0, 0)));
    }
    if n == 1 {
        return Ok((DMatrix::identity(1, 1), a.clone()));
    }
    let (mut z, mut t) = nalgebra::linalg::Hessenberg::new(a.clone()).unpack();
    // Below the subdiagonal the Hessenberg form is zero up to rounding: make it exact.
    for j in 0..n {
        for i in j + 2..n {
            t[(i, j)] = C64::new(0.0, 0.0);
        }
    }
    let norm = t
        .iter()
        .map(|x| modulus(*x))
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    let eps = f64::EPSILON;
    let max_iterations = 100 * n;
    let mut total = 0usize;
    let mut since_deflation = 0usize;
    let mut hi = n - 1;
    while hi > 0 {
        // Deflate: find the start of the unreduced block ending at `hi`.
        let mut lo = hi;
        while lo > 0 {
            let sub = cabs1(t[(lo, lo - 1)]);
            let scale = cabs1(t[(lo, lo)]) + cabs1(t[(lo - 1, lo - 1)]);
            if sub <= eps * scale || sub <= eps * eps * norm {
                t[(lo, lo - 1)] = C64::new(0.0, 0.0);
                break;
            }
            lo -= 1;
        }
        if lo == hi {
            hi -= 1;
            since_deflation = 0;
            continue;
        }
        total += 1;
        since_deflation += 1;
        if total > max_iterations {
            return Err(EigenError::NoConvergence(total));
        }
        let shift = if since_deflation % 11 == 10 {
            // Exceptional shift (breaks cycles), as in LAPACK's zlahqr.
            t[(hi, hi)] + C64::new(0.75 * t[(hi, hi - 1)].norm(), 0.0)
        } else {
            wilkinson_shift(
                t[(hi - 1, hi - 1)],
                t[(hi - 1, hi)],
                t[(hi, hi - 1)],
                t[(hi, hi)],
            )
        };
        // Implicit single-shift QR sweep on rows/columns lo..=hi (bulge chasing).
        let mut x = t[(lo, lo)] - shift;
        let mut y = t[(lo + 1, lo)];
        for k in lo..hi {
            let g = Givens::new(x, y);
            let first_col = if k > lo { k - 1 } else { k };
            g.rows(&mut t, k, first_col..n);
            g.cols(&mut t, k, 0..(k + 3).min(hi + 1));
            g.cols(&mut z, k, 0..n);
            if k > lo {
                t[(k + 1, k - 1)] = C64::new(0.0, 0.0);
            }
            if k + 1 < hi {
                x = t[(k + 1, k)];
                y = t[(k + 2, k)];
            }
        }
    }
    Ok((z, t))
}

/// Eigenvalues and unit-norm eigenvectors (columns) of `a`.
///
/// The eigenvectors of the triangular factor come from back substitution; a near-zero pivot
/// `t_ii - t_kk` (a repeated eigenvalue) is replaced by `eps |T|`, which yields a vector in
/// the eigenspace whose residual the caller checks.
pub fn eigen(a: &DMatrix<C64>) -> Result<(DVector<C64>, DMatrix<C64>), EigenError> {
    let n = a.nrows();
    let (z, t) = schur(a)?;
    let norm = t
        .iter()
        .map(|x| modulus(*x))
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    let small = f64::EPSILON * norm;
    let values = DVector::from_fn(n, |i, _| t[(i, i)]);
    // The eigenvectors of `t` (column k: 1 at k, zero below), then mapped by `z` at once.
    let mut x = DMatrix::<C64>::zeros(n, n);
    for k in 0..n {
        x[(k, k)] = C64::new(1.0, 0.0);
        for i in (0..k).rev() {
            let mut sum = C64::new(0.0, 0.0);
            for j in i + 1..=k {
                sum += t[(i, j)] * x[(j, k)];
            }
            let mut pivot = t[(i, i)] - t[(k, k)];
            if modulus(pivot) < small {
                pivot = C64::new(small, 0.0);
            }
            x[(i, k)] = -sum / pivot;
        }
    }
    let mut vectors = product(&z, &x);
    for mut v in vectors.column_iter_mut() {
        let nv = v.norm();
        v /= C64::new(nv, 0.0);
    }
    Ok((values, vectors))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn random_matrix(n: usize, seed: &mut u64) -> DMatrix<C64> {
        let mut next = move || {
            *seed ^= *seed << 13;
            *seed ^= *seed >> 7;
            *seed ^= *seed << 17;
            (*seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        DMatrix::from_fn(n, n, |_, _| C64::new(next(), next()))
    }

    fn residual(a: &DMatrix<C64>, values: &DVector<C64>, vectors: &DMatrix<C64>) -> f64 {
        let norm = a.iter().map(|x| x.norm()).fold(0.0, f64::max);
        let mut worst: f64 = 0.0;
        for k in 0..a.nrows() {
            let v = vectors.column(k);
            let r = a * v - v * values[k];
            worst = worst.max(r.norm() / norm);
        }
        worst
    }

    /// Random complex matrices of the sizes the track uses: every eigenpair satisfies
    /// `A v = lambda v` to a few hundred rounding units, and the Schur form reproduces `A`.
    #[test]
    fn random_matrices_decompose() {
        let mut seed = 0x9E37_79B9_7F4A_7C15;
        for n in [2, 3, 5, 8, 17, 34, 50] {
            let a = random_matrix(n, &mut seed);
            let (z, t) = schur(&a).unwrap();
            let back = &z * &t * z.adjoint();
            let err = (&back - &a).norm() / a.norm();
            assert!(err < 1e-13, "n = {n}: Schur reconstruction {err:e}");
            for j in 0..n {
                for i in j + 1..n {
                    assert_eq!(t[(i, j)], C64::new(0.0, 0.0), "triangular");
                }
            }
            let (values, vectors) = eigen(&a).unwrap();
            let res = residual(&a, &values, &vectors);
            assert!(res < 1e-12, "n = {n}: eigen residual {res:e}");
            // The trace is the sum of the eigenvalues.
            let trace: C64 = (0..n).map(|i| a[(i, i)]).sum();
            let sum: C64 = values.iter().sum();
            assert!((trace - sum).norm() < 1e-12 * n as f64, "trace");
        }
    }

    /// A damped oscillator chain with known eigenvalues: the companion-like state matrix of
    /// `x'' + 2 zeta w x' + w^2 x = 0` for several decoupled `(w, zeta)` has eigenvalues
    /// `-zeta w +- i w sqrt(1 - zeta^2)`; also a real, undamped (skew) case.
    #[test]
    fn oscillators_have_their_closed_form_eigenvalues() {
        let cases = [(10.0, 0.0), (100.0, 0.05), (2000.0, 0.4), (3.0e4, 0.01)];
        let n = cases.len();
        let mut a = DMatrix::<C64>::zeros(2 * n, 2 * n);
        for (k, &(w, zeta)) in cases.iter().enumerate() {
            a[(k, n + k)] = C64::new(w, 0.0);
            a[(n + k, k)] = C64::new(-w, 0.0);
            a[(n + k, n + k)] = C64::new(-2.0 * zeta * w, 0.0);
        }
        // Mix the blocks with a unitary similarity so that the solver sees a full matrix.
        let mut seed = 7;
        let q = random_matrix(2 * n, &mut seed).qr().q();
        let full = &q * &a * q.adjoint();
        let (values, vectors) = eigen(&full).unwrap();
        assert!(residual(&full, &values, &vectors) < 1e-12);
        for &(w, zeta) in &cases {
            for sign in [1.0, -1.0] {
                let expected = C64::new(-zeta * w, sign * w * (1.0 - zeta * zeta).sqrt());
                let best = values
                    .iter()
                    .map(|l| (l - expected).norm())
                    .fold(f64::INFINITY, f64::min);
                assert!(best < 1e-9 * w, "w = {w}, zeta = {zeta}: {best:e}");
            }
        }
    }

    #[test]
    fn non_finite_input_is_refused() {
        let mut a = DMatrix::<C64>::identity(3, 3);
        a[(1, 2)] = C64::new(f64::NAN, 0.0);
        assert_eq!(schur(&a).unwrap_err(), EigenError::NonFinite);
    }
}
