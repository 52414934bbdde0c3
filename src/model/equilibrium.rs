//! Static equilibrium: the state at rest from which every simulation starts.
//!
//! The suspension's springs are referenced so that, at equilibrium, each suspension carries
//! exactly its static load (F_A, F_B): this is the seed's `k_cz z_w0L` term of eq. 10-12.
//! The remaining balance is nonlinear (Hertz, and the curve term couples bounce and roll),
//! so it is solved by Newton's method, reduced to the two contact loads (see `solve`).

use nalgebra::{SMatrix, SVector};

use super::params::CouplingMode;
use super::system::{Forces, ModelError, State, WheelsetTrack, DOF, PHI_S, PHI_W, Z_RL, Z_S, Z_W};

type Positions = SVector<f64, DOF>;

/// Result of the equilibrium solve.
#[derive(Debug, Clone, PartialEq)]
pub struct Equilibrium {
    /// The state at rest (velocities zero).
    pub state: State,
    /// Newton iterations used.
    pub iterations: usize,
    /// Largest residual force or moment (N, N m) at the solution.
    pub residual: f64,
}

fn full_state(q: &Positions) -> State {
    let mut x = State::zeros();
    x.fixed_rows_mut::<DOF>(0).copy_from(q);
    x
}

/// Static residual: mass-scaled accelerations (forces and moments) at rest, with the
/// suspension reference placed so that each spring carries only its static load; and the
/// load scale at `q` ([`state_scale`]).
fn residual(
    model: &mut WheelsetTrack,
    t: f64,
    q: &Positions,
    place_reference: bool,
) -> (Positions, f64) {
    let p = &model.parameters;
    let d_s = p.suspension_half_distance;
    if place_reference {
        for i in 0..2 {
            let side = 1.0 - 2.0 * i as f64;
            let (bogie_z, _, _) = model.inputs.at(i, t);
            model.suspension_reference[i] = q[Z_W] + side * d_s * q[PHI_W] - bogie_z;
        }
    }
    let x = full_state(q);
    let f = model.forces(t, &x);
    let acc = model.accelerations(&x, &f);
    let scale = state_scale(model, t, &f);
    let p = &model.parameters;
    let masses = [
        p.wheelset_mass,
        p.wheelset_roll_inertia,
        p.rail_mass,
        p.rail_mass,
        p.sleeper_mass,
        p.sleeper_roll_inertia,
    ];
    (Positions::from_fn(|k, _| acc[k] * masses[k]), scale)
}

/// The contact loads from the wheelset's force and moment balance without the small curve
/// term and without creep forces (closed form, `docs/model.md` section 4):
/// `N_L + N_R = F_A + F_B + W`, `(d_c/2)(N_L - N_R) = d_s (F_A - F_B)`. Negative when the
/// suspension moment exceeds what the contact loads can balance.
fn closed_form_loads(model: &WheelsetTrack, t: f64) -> [f64; 2] {
    let p = &model.parameters;
    let [fa, fb] = suspension_loads_guess(model, t);
    let total = fa + fb + model.wheelset_weight;
    let difference = p.suspension_half_distance / (0.5 * p.contact_distance) * (fa - fb);
    [0.5 * (total + difference), 0.5 * (total - difference)]
}

/// The positions at which the track carries the contact loads `n` (N, both > 0) exactly
/// and each wheel sits the Hertz approach below its rail: the map that reduces the six
/// static balances to the wheelset's two (bounce and roll).
///
/// Sleeper on the two ballast end springs (`docs/model.md` section 4):
/// `z_s = -(N_L + N_R) / (2 k_b)`, `phi_s = d_r (N_R - N_L) / (2 k_b d_b^2)`; rail pads
/// in series: `z_r = z_seat - N / k_rz`; Hertz (seed eq. 1 inverted):
/// `z_wheel = z_r - (N / K_H)^(2/3) - input` (the contact input, raw deviation or
/// trajectory, at `t`); then `z_wheel = z_w + (+-d_c/2) phi_w`.
fn positions_for_loads(model: &WheelsetTrack, t: f64, n: [f64; 2]) -> Positions {
    let p = &model.parameters;
    let k_b = p.ballast_stiffness;
    let z_s = -(n[0] + n[1]) / (2.0 * k_b);
    let phi_s =
        p.rail_seat_half_distance * (n[1] - n[0]) / (2.0 * k_b * p.ballast_half_distance.powi(2));
    let s = model.distance_rolled(t);
    let mut q = Positions::zeros();
    q[Z_S] = z_s;
    q[PHI_S] = phi_s;
    let mut wheel_z = [0.0; 2];
    for i in 0..2 {
        let side = 1.0 - 2.0 * i as f64;
        let seat = z_s + side * p.rail_seat_half_distance * phi_s;
        q[Z_RL + i] = seat - n[i] / p.pad_stiffness;
        let w = &model.wheels[i];
        wheel_z[i] = q[Z_RL + i] - w.hertz.penetration(n[i]) - w.input(s);
    }
    // z_wheel = z_w + arm phi_w on each side.
    let (a0, a1) = (model.wheels[0].arm, model.wheels[1].arm);
    q[PHI_W] = (wheel_z[0] - wheel_z[1]) / (a0 - a1);
    q[Z_W] = wheel_z[0] - a0 * q[PHI_W];
    q
}

/// The downward loads the suspension puts on the wheelset at rest, as far as they are known
/// before the solve: the static loads F_A, F_B in standalone mode; in coupled mode the
/// spring force `k_cz (z_susp - z_b)` with the wheelset at the reference (z_susp = 0),
/// which leaves out the wheelset's own static displacement: small against a loaded
/// bogie's (~1e-4 m against ~1e-2 m), but not with the bogie at rest, where a spin creep
/// moment can roll the wheelset until its springs carry many times its weight (hence
/// [`state_scale`] for the tolerances).
fn suspension_loads_guess(model: &WheelsetTrack, t: f64) -> [f64; 2] {
    match model.parameters.coupling_mode {
        CouplingMode::Standalone => model.static_loads,
        CouplingMode::Coupled => {
            let k = model.parameters.primary_stiffness;
            [0, 1].map(|i| {
                let (bogie_z, _, force_ext) = model.inputs.at(i, t);
                model.static_loads[i] - k * bogie_z - force_ext
            })
        }
    }
}

/// The load scale before the solve, `|F_A| + |F_B| + |W|`, N (at least 1 N). In coupled
/// mode each suspension load counts with the magnitudes of its parts (static load, spring
/// force of the bogie input, external force), so that parts which nearly cancel do not
/// shrink the scale below the size of the forces whose rounding sets the residual. The
/// tolerances are relative to [`state_scale`], which is at least this.
fn load_scale(model: &WheelsetTrack, t: f64) -> f64 {
    let suspension: f64 = match model.parameters.coupling_mode {
        CouplingMode::Standalone => model.static_loads.iter().map(|f| f.abs()).sum(),
        CouplingMode::Coupled => {
            let k = model.parameters.primary_stiffness;
            (0..2)
                .map(|i| {
                    let (bogie_z, _, force_ext) = model.inputs.at(i, t);
                    model.static_loads[i].abs() + (k * bogie_z).abs() + force_ext.abs()
                })
                .sum()
        }
    };
    (suspension + model.wheelset_weight.abs()).max(1.0)
}

/// The load scale at a state with forces `f`, N: the largest of [`load_scale`], the loads
/// the suspension puts on the wheelset there plus its weight (`|S_L| + |S_R| + |W|`), and
/// the contact loads (`|N_L| + |N_R|`). In standalone mode with the reference placed, the
/// suspension forces are the static loads, so this is [`load_scale`] up to the curve term.
/// In coupled mode the springs are at free length at the reference, and the scale before
/// the solve counts only the spring force of the bogie input: when the wheelset's own
/// static displacement is not small against it (a spin creep moment rolling a light
/// wheelset, whose springs then carry many times its weight), the balances carry forces
/// far above that scale, and the residual's rounding floor (pad and ballast springs on
/// the track's deflection) scales with them.
fn state_scale(model: &WheelsetTrack, t: f64, f: &Forces) -> f64 {
    let suspension: f64 = f.suspension_on_wheelset.iter().map(|s| s.abs()).sum();
    let contact: f64 = f.contact.iter().map(|c| c.normal_force.abs()).sum();
    let at_state = (suspension + model.wheelset_weight.abs()).max(contact);
    if at_state.is_finite() {
        load_scale(model, t).max(at_state)
    } else {
        load_scale(model, t)
    }
}

/// Solves the static balance at time `t` (with the irregularity under the contact points
/// at that time), sets `model.suspension_reference` accordingly, and returns the state
/// at rest.
///
/// Converged when the largest residual force is below `1e-12` of the load scale
/// (`|F_A| + |F_B| + |W|`, or the suspension and contact loads at the state where they
/// are larger: [`state_scale`]), or, where rounding in the stiff balances keeps it above that,
/// when it is at the resolution of the positions and below `5e-10` of the load scale with
/// both wheels loaded (see `resolved`): both below the 1e-9 that the tests ask for.
///
/// In [`CouplingMode::Coupled`] the springs keep their free length at the unloaded
/// reference (`suspension_reference` = 0): the state is the balance of the wheelset and the
/// track under the suspension forces `-k_cz (z_susp - z_b)` for the bogie inputs at `t`
/// (what the partner imposes at initialization), so a coupled run starts at rest.
///
/// # Errors
/// [`ModelError::Equilibrium`] when no equilibrium with both wheels in contact exists, naming
/// why: the total load does not press the wheelset onto the rails, or a wheel lifts off
/// (the balance asks for a negative contact load: the suspension's roll moment, or the spin
/// creep moment, is more than the contact loads can balance), or the roll moment does not
/// depend on how the load is shared.
pub fn static_equilibrium(model: &mut WheelsetTrack, t: f64) -> Result<Equilibrium, ModelError> {
    let [fa, fb] = suspension_loads_guess(model, t);
    let total = fa + fb + model.wheelset_weight;
    if total <= 0.0 {
        return Err(ModelError::Equilibrium(format!(
            "the wheelset is not pressed onto the rails (total load {total:.6e} N <= 0)"
        )));
    }
    let place_reference = match model.parameters.coupling_mode {
        CouplingMode::Standalone => true,
        CouplingMode::Coupled => {
            model.suspension_reference = [0.0, 0.0];
            false
        }
    };
    let start = closed_form_loads(model, t);
    solve(model, t, start, place_reference)
}

/// The quasi-static state at time `t`: the static balance with the suspension springs
/// kept where they are (the coach fixed), the irregularity under the contacts at `t`. The
/// limit of a passage at vanishing speed. `guess`: a nearby state (e.g. the previous one);
/// its contact loads start the iteration.
pub fn quasi_static_state(
    model: &mut WheelsetTrack,
    t: f64,
    guess: &State,
) -> Result<Equilibrium, ModelError> {
    let f = model.forces(t, guess);
    let n = [f.contact[0].normal_force, f.contact[1].normal_force];
    let start = if n.iter().all(|&v| v > 0.0) {
        n
    } else {
        closed_form_loads(model, t)
    };
    solve(model, t, start, false)
}

const SIDES: [&str; 2] = ["left", "right"];
/// Convergence target: the largest residual relative to the load scale.
const TOLERANCE: f64 = 1e-12;
/// Iteration limits of the reduced (2-D) and the full (6-D) Newton iterations.
const MAX_REDUCED_ITERATIONS: usize = 80;
const MAX_POLISH_ITERATIONS: usize = 20;

/// Solves the six static balances.
///
/// Structure used: at rest the track (rails on pads, sleeper on the ballast) is linear and
/// carries whatever contact loads `N_L, N_R` the wheels put on it, and the creep forces at
/// rest depend only on each wheel's own load. So [`positions_for_loads`] satisfies the four
/// track balances exactly for any `N > 0`, and only the wheelset's bounce and roll balances
/// remain: two equations in `(N_L, N_R)`, nearly linear (`N_L + N_R = F_A + F_B + W - m_w
/// a_c phi_w`, `(d_c/2)(N_L - N_R) + r (F_yL + F_yR) = d_s (F_A - F_B)`), unlike the
/// six-coordinate form in which the Hertz stiffness `(3/2) K_H^(2/3) N^(1/3)` varies by
/// orders of magnitude between a lightly and a heavily loaded wheel.
///
/// Newton's method on `(N_L, N_R)` with a central-difference Jacobian and an Armijo
/// backtracking line search on the residual norm; a step never removes more than 7/8 of a
/// wheel's load, so both wheels stay in contact. When the Newton step keeps asking for a
/// negative load on a wheel whose load is already below `1e-9` of the load scale, no
/// equilibrium in contact exists: the wheel lifts off. A final six-coordinate Newton
/// iteration polishes the state if rounding in the reduction left the full residual above
/// the tolerance, or if the reduced line search finds no descent; it accepts a state whose
/// residual is at the rounding floor of the positions (`resolved`). All loops are bounded.
fn solve(
    model: &mut WheelsetTrack,
    t: f64,
    start: [f64; 2],
    place_reference: bool,
) -> Result<Equilibrium, ModelError> {
    let initial_scale = load_scale(model, t);
    let half_dc = 0.5 * model.parameters.contact_distance;
    // Bounce residual in N, roll residual turned into N by the contact arm d_c/2; the load
    // scale at the state.
    let reduced = |model: &mut WheelsetTrack, n: [f64; 2]| {
        let q = positions_for_loads(model, t, n);
        let (r, scale) = residual(model, t, &q, place_reference);
        (
            q,
            r,
            SVector::<f64, 2>::new(r[Z_W], r[PHI_W] / half_dc),
            scale,
        )
    };
    let mut n = start.map(|v| {
        if v.is_finite() {
            v.max(1e-3 * initial_scale)
        } else {
            initial_scale
        }
    });
    let (mut q, mut r, mut g, mut scale) = reduced(model, n);
    let mut iterations = 0;
    'newton: while iterations < MAX_REDUCED_ITERATIONS {
        let tolerance = TOLERANCE * scale;
        if !(r.amax().is_finite() && g.norm().is_finite()) {
            return Err(ModelError::Equilibrium(format!(
                "residual not finite at contact loads N_L = {:.6e} N, N_R = {:.6e} N",
                n[0], n[1]
            )));
        }
        if r.amax() <= tolerance {
            return Ok(finish(model, t, q, iterations, place_reference));
        }
        if g.amax() <= tolerance {
            break; // the wheelset balances; the rest is rounding in the track map
        }
        // Finite-difference Jacobian d g / d N with steps of 1e-6 of the load scale (not of
        // each load: the rounding noise of the heavy wheel's force would swamp a step
        // relative to a nearly lifted wheel's load); central where the load allows,
        // forward otherwise (g is nearly linear in N).
        let mut jacobian = SMatrix::<f64, 2, 2>::zeros();
        for k in 0..2 {
            let h = 1e-6 * scale;
            let mut plus = n;
            plus[k] += h;
            let column = if n[k] > 2.0 * h {
                let mut minus = n;
                minus[k] -= h;
                (reduced(model, plus).2 - reduced(model, minus).2) / (2.0 * h)
            } else {
                (reduced(model, plus).2 - g) / h
            };
            jacobian.set_column(k, &column);
        }
        let Some(step) = jacobian.lu().solve(&(-g)) else {
            return Err(ModelError::Equilibrium(format!(
                "the roll moment does not depend on how the load is shared between the \
                 wheels (singular balance at N_L = {:.6e} N, N_R = {:.6e} N: the spin creep \
                 moment r F_y cancels the contact moment (d_c/2) N)",
                n[0], n[1]
            )));
        };
        if let Some(e) = lift_off(model, t, n, step, 1e-9 * scale) {
            return Err(e);
        }
        // Keep both wheels in contact: at most 7/8 of a wheel's load goes in one step.
        let mut lambda: f64 = 1.0;
        for i in 0..2 {
            if step[i] < 0.0 {
                lambda = lambda.min(0.875 * n[i] / -step[i]);
            }
        }
        // Armijo backtracking on |g|: accept when |g(N + lambda s)| <= (1 - 1e-4 lambda) |g|.
        let current = g.norm();
        loop {
            let trial = [n[0] + lambda * step[0], n[1] + lambda * step[1]];
            let (q_t, r_t, g_t, scale_t) = reduced(model, trial);
            if g_t.norm() <= (1.0 - 1e-4 * lambda) * current {
                (n, q, r, g, scale) = (trial, q_t, r_t, g_t, scale_t);
                break;
            }
            lambda *= 0.5;
            if lambda < 1e-12 {
                // Stuck against a wheel that the step wants to unload: it lifts off.
                if let Some(e) = lift_off(model, t, n, step, f64::INFINITY) {
                    return Err(e);
                }
                // No descent of the reduced residual (its rounding floor, or creep terms
                // that the reduction resolves less finely): the six-coordinate iteration
                // takes over, and accepts the state at the positions' resolution.
                break 'newton;
            }
        }
        iterations += 1;
    }
    polish(model, t, q, iterations, place_reference)
}

/// The lift-off error when the Newton step from the loads `n` asks for a negative load on a
/// wheel whose load is already at most `threshold`.
fn lift_off(
    model: &WheelsetTrack,
    t: f64,
    n: [f64; 2],
    step: SVector<f64, 2>,
    threshold: f64,
) -> Option<ModelError> {
    let i = (0..2).find(|&i| n[i] + step[i] <= 0.0 && n[i] <= threshold)?;
    let asked = n[i] + step[i];
    let [nl, nr] = closed_form_loads(model, t);
    let [fa, fb] = suspension_loads_guess(model, t);
    Some(ModelError::Equilibrium(format!(
        "no equilibrium in contact: the {} wheel lifts off (the balance asks for \
         N = {asked:.4e} N < 0 on it; suspension loads F_A = {fa:.6e} N, F_B = {fb:.6e} N, \
         closed-form contact loads without creep and curve terms N_L = {nl:.6e} N, \
         N_R = {nr:.6e} N)",
        SIDES[i]
    )))
}

/// Relative change of the positions (16 units in the last place) that measures the
/// resolution of the residual in floating point.
const RESOLUTION_STEP: f64 = 16.0 * f64::EPSILON;
/// The largest residual accepted at the rounding floor, relative to the load scale: below
/// the 1e-9 that the tests ask for.
const RESOLVED_LIMIT: f64 = 5e-10;

/// Whether the state `q` is balanced as far as floating point can
/// tell: the residual is no larger than the change that a perturbation of the positions
/// by a few units in the last place makes (so no representable state is measurably
/// better), at most `RESOLVED_LIMIT` of the load scale, and both wheels carry load.
///
/// The residual's rounding floor is set by the largest terms of each balance (spring
/// forces of stiff suspensions, pads and Hertz contacts on positions that include the
/// track's deflection and the irregularity), not by the load scale: on extreme parameter
/// sets it lies between 1e-12 and 1e-10 of the load scale, above the 1e-12 target, and
/// Newton's method then stalls there.
fn resolved(model: &mut WheelsetTrack, t: f64, q: &Positions, place_reference: bool) -> bool {
    // Also places the suspension reference at `q` for the contact check.
    let (r, scale) = residual(model, t, q, place_reference);
    let amax = r.amax();
    if !(amax.is_finite() && amax <= RESOLVED_LIMIT * scale) {
        return false;
    }
    let f = model.forces(t, &full_state(q));
    if !f.contact.iter().all(|c| c.normal_force > 0.0) {
        return false;
    }
    let floor = [-1.0, 1.0]
        .iter()
        .map(|&j| {
            let shifted = q.map(|v| v * (1.0 + j * RESOLUTION_STEP));
            (residual(model, t, &shifted, place_reference).0 - r).amax()
        })
        .fold(0.0, f64::max);
    // A residual this small is converged whatever the floor estimate says: the position
    // error it leaves is below 1e-10 of the static deflection (the floor estimate shifts
    // the positions relatively and so underestimates it when a coordinate is near zero).
    amax <= floor || amax <= CONVERGED_LIMIT * scale
}

/// Residual, relative to the load scale, below which a state counts as balanced without
/// the rounding-floor test of [`resolved`].
const CONVERGED_LIMIT: f64 = 1e-10;

/// Leaves the suspension reference consistent with the returned state.
fn finish(
    model: &mut WheelsetTrack,
    t: f64,
    q: Positions,
    iterations: usize,
    place_reference: bool,
) -> Equilibrium {
    let (r, _) = residual(model, t, &q, place_reference);
    Equilibrium {
        state: full_state(&q),
        iterations,
        residual: r.amax(),
    }
}

/// Newton's method on all six coordinates from a state close to the solution (central-
/// difference Jacobian, Armijo backtracking on the residual norm).
fn polish(
    model: &mut WheelsetTrack,
    t: f64,
    mut q: Positions,
    mut iterations: usize,
    place_reference: bool,
) -> Result<Equilibrium, ModelError> {
    let (mut r, mut scale) = residual(model, t, &q, place_reference);
    'newton: for _ in 0..MAX_POLISH_ITERATIONS {
        if !r.amax().is_finite() {
            break;
        }
        if r.amax() <= TOLERANCE * scale {
            return Ok(finish(model, t, q, iterations, place_reference));
        }
        let mut jacobian = SMatrix::<f64, DOF, DOF>::zeros();
        for k in 0..DOF {
            let h = 1e-7 * q[k].abs().max(1e-5);
            let (mut plus, mut minus) = (q, q);
            plus[k] += h;
            minus[k] -= h;
            let column = (residual(model, t, &plus, place_reference).0
                - residual(model, t, &minus, place_reference).0)
                / (2.0 * h);
            jacobian.set_column(k, &column);
        }
        let Some(step) = jacobian.lu().solve(&(-r)) else {
            break;
        };
        let current = r.norm();
        let mut lambda = 1.0;
        loop {
            let trial = q + step * lambda;
            let (r_trial, scale_trial) = residual(model, t, &trial, place_reference);
            if r_trial.norm() <= (1.0 - 1e-4 * lambda) * current {
                (q, r, scale) = (trial, r_trial, scale_trial);
                break;
            }
            lambda *= 0.5;
            if lambda < 1e-6 {
                // No descent along the Newton direction: the residual is at its rounding
                // floor (or the Jacobian is wrong there); `resolved` decides.
                break 'newton;
            }
        }
        iterations += 1;
    }
    if resolved(model, t, &q, place_reference) {
        return Ok(finish(model, t, q, iterations, place_reference));
    }
    // The likely cause when the rigid balance already unloads a wheel: say so.
    let closed = closed_form_loads(model, t);
    let cause = match (0..2).find(|&i| closed[i] <= 0.0) {
        Some(i) => format!(
            "; the closed-form contact loads without creep and curve terms, N_L = {:.6e} N, \
             N_R = {:.6e} N, ask for a negative load: the {} wheel probably lifts off (the \
             suspension's roll moment is more than the contact loads can balance)",
            closed[0], closed[1], SIDES[i]
        ),
        None => String::new(),
    };
    Err(ModelError::Equilibrium(format!(
        "Newton did not converge after {iterations} iterations (largest residual {:.3e} N, \
         load scale {:.3e} N){cause}",
        r.amax(),
        scale
    )))
}
