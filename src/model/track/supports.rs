//! One span ("bay") of a rail on its support, reduced to one wavenumber of the periodic
//! (ring) track (docs/track.md, section 3.1).
//!
//! The ring has `N` identical bays. Bay `j` holds the rail nodes from its sleeper (node 0,
//! at `x = j s`) up to, not including, the next sleeper, and the sleeper under node 0. Its
//! dofs are `q_j = [w_0, theta_0, ..., w_{n_e-1}, theta_{n_e-1}, u_s]`. A motion of the
//! whole ring is a sum of Bloch waves `q_j = Q e^{i mu j}`, `mu = 2 pi m / N`, and on each
//! wave the equations of motion reduce to the bay's
//!
//! ```text
//!     M(mu) Q'' + C(mu) Q' + K(mu) Q = F,      M(mu) = sum_elements P^H m_e P, ...
//! ```
//!
//! where `P` maps an element's four dofs to the bay's, with the factor `e^{i mu}` on the dofs
//! of the last element's far node (it is node 0 of the next bay). The matrices are Hermitian;
//! `mu` and `-mu` give complex-conjugate ones.
//!
//! The two rails share the sleepers. With a track symmetric about its centre line the motion
//! splits exactly into an in-phase part (both rails alike, sleeper bounce) and an
//! anti-phase part (rails opposite, sleeper roll), each a single rail on one chain of
//! supports:
//!
//! | part | sleeper mass per rail | ballast stiffness and damping per rail |
//! |---|---|---|
//! | in-phase | `M_s / 2` | `k_b`, `c_b` (one sleeper end) |
//! | anti-phase | `I_s / (2 d_r^2)` | `k_b (d_b/d_r)^2`, `c_b (d_b/d_r)^2` |
//!
//! (the anti-phase sleeper coordinate is the rail seat's displacement `d_r phi_s`).

use nalgebra::DMatrix;

use super::beam::{element_mass, element_stiffness, local_flexibility, shape, Section};
use super::eigen::C64;

/// How the rail displacement at a point of the bay is read from the bay's dofs.
// One value per track part, never in a collection: the size difference costs nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Rail {
    /// A Timoshenko beam of `elements` elements of length `length` (shear parameter `phi`).
    Beam {
        elements: usize,
        length: f64,
        phi: f64,
        mass: [[f64; 4]; 4],
        stiffness: [[f64; 4]; 4],
        section: Section,
    },
    /// A single rail mass (the lumped track): the rail is dof 0, the same everywhere.
    Point { mass: f64 },
}

/// The spring-damper chain under the rail at each sleeper (per rail, for one part).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Support {
    /// Pad between the rail node and the sleeper, N/m and N s/m.
    pub pad_stiffness: f64,
    pub pad_damping: f64,
    /// Sleeper mass per rail, kg. `None`: no sleeper, the pad goes to the ground.
    pub sleeper_mass: Option<f64>,
    /// Ballast under the sleeper, N/m and N s/m (unused without a sleeper).
    pub ballast_stiffness: f64,
    pub ballast_damping: f64,
}

/// One bay of one part (in-phase or anti-phase).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Bay {
    pub rail: Rail,
    pub support: Support,
    /// Sleeper spacing, m (the bay's length).
    pub spacing: f64,
}

/// Position of a point in a bay: the element it lies in and the weights of that element's
/// four dofs (rail displacement `w = sum weights[a] q[dof a]`), the finite element's own
/// interpolation, which is exact for static loads; and the weights of the smooth
/// interpolation through which the moving contact meets the modes
/// ([`Bay::coupling_dof`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Point {
    pub element: usize,
    pub weights: [f64; 4],
    /// Weights of `dw/dx`, 1/m (zero for the point rail).
    pub slope_weights: [f64; 4],
    /// Weights of the coupling interpolation on [`Bay::coupling_dof`]`(element, a)`, and of
    /// its slope, 1/m.
    pub coupling: [f64; 4],
    pub coupling_slope: [f64; 4],
    /// The element's own flexibility under a load at this point, m/N
    /// ([`super::beam::local_flexibility`]; zero at nodes and for the point rail), and its
    /// derivative along the rail, 1/N.
    pub local_flexibility: f64,
    pub local_flexibility_slope: f64,
}

impl Bay {
    /// A beam bay of `elements` elements.
    pub fn beam(section: &Section, spacing: f64, elements: usize, support: Support) -> Self {
        let length = spacing / elements as f64;
        Self {
            rail: Rail::Beam {
                elements,
                length,
                phi: section.shear_parameter(length),
                mass: element_mass(section, length),
                stiffness: element_stiffness(section, length),
                section: *section,
            },
            support,
            spacing,
        }
    }

    /// Number of rail dofs.
    fn rail_dofs(&self) -> usize {
        match self.rail {
            Rail::Beam { elements, .. } => 2 * elements,
            Rail::Point { .. } => 1,
        }
    }

    /// Number of dofs of the bay (rail, then the sleeper if any).
    pub fn dofs(&self) -> usize {
        self.rail_dofs() + usize::from(self.support.sleeper_mass.is_some())
    }

    /// Index of the sleeper dof, if any.
    pub fn sleeper_dof(&self) -> Option<usize> {
        self.support.sleeper_mass.map(|_| self.rail_dofs())
    }

    /// Number of elements of the shape tables (1 for the point rail).
    pub fn elements(&self) -> usize {
        match self.rail {
            Rail::Beam { elements, .. } => elements,
            Rail::Point { .. } => 1,
        }
    }

    /// Bay dof and whether it belongs to the next bay (factor `e^{i mu}`), for local dof `a`
    /// of element `e`. The point rail has one "element" whose dof 0 is the rail.
    pub fn element_dof(&self, e: usize, a: usize) -> (usize, bool) {
        match self.rail {
            Rail::Beam { elements, .. } => {
                let node = e + a / 2;
                if node == elements {
                    (a % 2, true)
                } else {
                    (2 * node + a % 2, false)
                }
            }
            Rail::Point { .. } => (0, false),
        }
    }

    /// The dof of coupling weight `a` of element `e`, and whether it belongs to the next
    /// bay: the rail deflections `w` of four consecutive nodes of the span around the element
    /// (nodes `s..s+4`, `s = clamp(e - 1, 0, n_e - 3)`; node `n_e` is the next sleeper's),
    /// through which a cubic Lagrange polynomial interpolates. Smooth on the scale of the
    /// modes and blind to the element's interior, whose shape functions are nearly linear
    /// for short elements (`Phi >> 1`, docs/track.md, section 3.2); a stencil never crosses a
    /// sleeper, where the rail's slope has a kink. Fewer than three elements: all the span's
    /// nodes (lower degree), the unused weights zero.
    pub fn coupling_dof(&self, e: usize, a: usize) -> (usize, bool) {
        match self.rail {
            Rail::Beam { elements, .. } => {
                let (start, count) = Self::stencil(elements, e);
                let node = start + a.min(count - 1);
                if node == elements {
                    (0, true)
                } else {
                    (2 * node, false)
                }
            }
            Rail::Point { .. } => (0, false),
        }
    }

    /// First node and number of nodes of element `e`'s coupling stencil.
    fn stencil(elements: usize, e: usize) -> (usize, usize) {
        if elements >= 3 {
            (e.saturating_sub(1).min(elements - 3), 4)
        } else {
            (0, elements + 1)
        }
    }

    /// Lagrange weights (and their derivatives, per node spacing) at `u` nodes from the
    /// stencil's first node, for `count` nodes at unit spacing.
    fn lagrange(u: f64, count: usize) -> ([f64; 4], [f64; 4]) {
        let mut w = [0.0; 4];
        let mut dw = [0.0; 4];
        for j in 0..count {
            let mut value = 1.0;
            let mut derivative = 0.0;
            for k in 0..count {
                if k == j {
                    continue;
                }
                let denom = j as f64 - k as f64;
                // d/du of the product: sum over the factor differentiated.
                derivative = derivative * (u - k as f64) / denom + value / denom;
                value *= (u - k as f64) / denom;
            }
            w[j] = value;
            dw[j] = derivative;
        }
        (w, dw)
    }

    /// The element and weights at `xi` in `[0, spacing)` from the bay's sleeper.
    pub fn point(&self, xi: f64) -> Point {
        match self.rail {
            Rail::Beam {
                elements,
                length,
                phi,
                ref section,
                ..
            } => {
                let u = (xi / length).clamp(0.0, elements as f64);
                let e = (u.floor() as usize).min(elements - 1);
                let zeta = (u - e as f64).clamp(0.0, 1.0);
                let s = shape(phi, length, zeta);
                let (start, count) = Self::stencil(elements, e);
                let (coupling, dc) = Self::lagrange(e as f64 + zeta - start as f64, count);
                let coupling_slope = dc.map(|d| d / length);
                let flex = local_flexibility(section, length, zeta);
                let dz = 1e-6;
                let slope = (local_flexibility(section, length, (zeta + dz).min(1.0))
                    - local_flexibility(section, length, (zeta - dz).max(0.0)))
                    / (((zeta + dz).min(1.0) - (zeta - dz).max(0.0)) * length);
                Point {
                    element: e,
                    weights: s.n_w,
                    slope_weights: s.dn_w,
                    coupling,
                    coupling_slope,
                    local_flexibility: flex,
                    local_flexibility_slope: slope,
                }
            }
            Rail::Point { .. } => Point {
                element: 0,
                weights: [1.0, 0.0, 0.0, 0.0],
                slope_weights: [0.0; 4],
                coupling: [1.0, 0.0, 0.0, 0.0],
                coupling_slope: [0.0; 4],
                local_flexibility: 0.0,
                local_flexibility_slope: 0.0,
            },
        }
    }

    /// `(M, C, K)` of the bay on the wave `mu` (module documentation).
    pub fn matrices(&self, mu: f64) -> (DMatrix<C64>, DMatrix<C64>, DMatrix<C64>) {
        let n = self.dofs();
        let mut m = DMatrix::<C64>::zeros(n, n);
        let mut c = DMatrix::<C64>::zeros(n, n);
        let mut k = DMatrix::<C64>::zeros(n, n);
        let next = C64::from_polar(1.0, mu);
        let one = C64::new(1.0, 0.0);
        match &self.rail {
            Rail::Beam {
                elements,
                mass,
                stiffness,
                ..
            } => {
                for e in 0..*elements {
                    for a in 0..4 {
                        let (ia, wa) = self.element_dof(e, a);
                        let pa = if wa { next } else { one };
                        for b in 0..4 {
                            let (ib, wb) = self.element_dof(e, b);
                            let pb = if wb { next } else { one };
                            let factor = pa.conj() * pb;
                            m[(ia, ib)] += factor * mass[a][b];
                            k[(ia, ib)] += factor * stiffness[a][b];
                        }
                    }
                }
            }
            Rail::Point { mass } => m[(0, 0)] += *mass,
        }
        let s = &self.support;
        let add_spring = |mat: &mut DMatrix<C64>, i: usize, j: Option<usize>, value: f64| {
            mat[(i, i)] += value;
            if let Some(j) = j {
                mat[(j, j)] += value;
                mat[(i, j)] -= value;
                mat[(j, i)] -= value;
            }
        };
        let sleeper = self.sleeper_dof();
        add_spring(&mut k, 0, sleeper, s.pad_stiffness);
        add_spring(&mut c, 0, sleeper, s.pad_damping);
        if let (Some(j), Some(ms)) = (sleeper, s.sleeper_mass) {
            m[(j, j)] += ms;
            k[(j, j)] += s.ballast_stiffness;
            c[(j, j)] += s.ballast_damping;
        }
        (m, c, k)
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// The default track's in-phase bay with `elements` elements per span.
    pub(crate) fn bay(elements: usize) -> Bay {
        let section = Section {
            bending_stiffness: 6.4155e6,
            shear_stiffness: 2.4393e8,
            mass_per_length: 60.37,
            rotary_inertia_per_length: 0.2398,
        };
        Bay::beam(
            &section,
            0.6,
            elements,
            Support {
                pad_stiffness: 6.5e7,
                pad_damping: 7.5e4,
                sleeper_mass: Some(125.5),
                ballast_stiffness: 1.3775e8,
                ballast_damping: 5.88e4,
            },
        )
    }

    /// Hermitian matrices; `-mu` gives the conjugates; at `mu = 0` a uniform rail
    /// translation carries the span's rail mass plus the sleeper's.
    #[test]
    fn bloch_matrices_are_hermitian() {
        for ne in [1, 2, 6] {
            let b = bay(ne);
            for mu in [0.0, 0.3, 2.0, std::f64::consts::PI] {
                let (m, c, k) = b.matrices(mu);
                for mat in [&m, &c, &k] {
                    assert!((mat - mat.adjoint()).norm() <= 1e-9 * mat.norm());
                }
                let (mm, _, km) = b.matrices(-mu);
                assert!((&mm - m.conjugate()).norm() <= 1e-12 * m.norm());
                assert!((&km - k.conjugate()).norm() <= 1e-12 * k.norm());
            }
            let (m, _, k) = b.matrices(0.0);
            let n = b.dofs();
            let mut rigid = nalgebra::DVector::<C64>::zeros(n);
            for node in 0..ne {
                rigid[2 * node] = C64::new(1.0, 0.0);
            }
            rigid[n - 1] = C64::new(1.0, 0.0);
            let mass = (rigid.adjoint() * &m * &rigid)[(0, 0)].re;
            assert!((mass - (60.37 * 0.6 + 125.5)).abs() < 1e-9, "{mass}");
            // The rigid translation of rail and sleeper together only compresses the ballast.
            let energy = (rigid.adjoint() * &k * &rigid)[(0, 0)].re;
            assert!(
                (energy - 1.3775e8).abs() < 1e-3 * 1.3775e8 * 1e-6,
                "{energy}"
            );
        }
    }

    #[test]
    fn points_interpolate_the_nodes() {
        let b = bay(6);
        let p = b.point(0.0);
        assert_eq!(p.element, 0);
        assert!((p.weights[0] - 1.0).abs() < 1e-14);
        let p = b.point(0.3);
        assert_eq!(p.element, 3);
        assert!((p.weights[0] - 1.0).abs() < 1e-12, "{:?}", p.weights);
        let p = b.point(0.6 - 1e-15);
        assert_eq!(p.element, 5);
        assert!((p.weights[2] - 1.0).abs() < 1e-9);
        assert_eq!(b.element_dof(5, 2), (0, true));
        assert_eq!(b.element_dof(5, 1), (11, false));
        assert_eq!(b.sleeper_dof(), Some(12));
        // Coupling stencils stay inside the span: first element nodes 0..4, last 3..7.
        assert_eq!(b.coupling_dof(0, 0), (0, false));
        assert_eq!(b.coupling_dof(0, 3), (6, false));
        assert_eq!(b.coupling_dof(5, 0), (6, false));
        assert_eq!(b.coupling_dof(5, 3), (0, true));
        assert_eq!(b.coupling_dof(2, 0), (2, false));
    }

    /// The coupling weights reproduce cubics exactly (values and slopes) and sum to one.
    #[test]
    fn coupling_interpolates_cubics() {
        let b = bay(6);
        let l = 0.1;
        let f = |x: f64| 0.3 - 2.0 * x + 5.0 * x * x - 7.0 * x * x * x;
        let df = |x: f64| -2.0 + 10.0 * x - 21.0 * x * x;
        for k in 0..60 {
            let xi = 0.01 * k as f64 + 0.003;
            let p = b.point(xi);
            let (mut v, mut d, mut sum) = (0.0, 0.0, 0.0);
            for a in 0..4 {
                let (dof, wraps) = b.coupling_dof(p.element, a);
                let node = if wraps { 6.0 } else { (dof / 2) as f64 };
                v += p.coupling[a] * f(node * l);
                d += p.coupling_slope[a] * f(node * l);
                sum += p.coupling[a];
            }
            assert!((sum - 1.0).abs() < 1e-12);
            assert!((v - f(xi)).abs() < 1e-12, "{xi}: {v} {}", f(xi));
            assert!((d - df(xi)).abs() < 1e-9, "{xi}: {d} {}", df(xi));
        }
    }
}
