//! The wheelset of [`WheelsetTrack`] over the discretely supported track
//! ([`DiscreteTrack`]): the static start and the fixed-step scheme of docs/track.md,
//! section 8.
//!
//! **Scheme**, per step `h` from `t_n` to `t_n+1 = t_n + h`:
//! 1. `prepare_step(h, s(t_n+1))`: the track advanced exactly to the step's end; the rail
//!    under each wheel is then `w = w_0 - G N` in the end loads `N`.
//! 2. The wheelset's bounce and roll `q = (z_w, phi_w)` by the trapezoidal rule (Newmark's
//!    average acceleration: second order, A-stable, no numerical damping),
//!    `q_n+1 = q_n + h v_n + h^2/4 (a_n + a_n+1)`, `v_n+1 = v_n + h/2 (a_n + a_n+1)`, with
//!    the end acceleration `a_n+1 = E N + g`: `E N` the normal loads' part (linear,
//!    [`WheelsetTrack::contact_influence`]), `g` the rest (suspension, creep, weight, curve
//!    term) from [`WheelsetTrack::wheel_side`] and [`WheelsetTrack::wheelset_accelerations`]
//!    at the end state, the wheelset's own contact law and creep.
//! 3. For a given `g` the wheels' contact points are affine in `N`, so the two Hertz
//!    equations at the step's end with the rail `w_0 - G N` are one monotone 2 x 2 problem
//!    (the solver of the minimal-wheel runner, `track::wheel`, at most 200 sweeps);
//!    `g` is then found by a chord Newton iteration (its 2 x 2 Jacobian by differences at
//!    the step's start), at most [`MAX_ITERATIONS`] iterations, an error otherwise.
//! 4. `finish_step(N)`.
//!
//! The contact is implicit (the stiff part); the whole step is second order in `h`.
//!
//! The simulation's 12-entry state keeps the wheelset's coordinates; its rail and sleeper
//! entries mirror the rail under each wheel and the sleeper nearest the wheels after each
//! step (docs/track.md, section 6), so that the outputs read them as with the lumped track.

use super::equilibrium::static_equilibrium;
use super::system::{
    FoldedContact, ModelError, RailMotion, State, WheelSide, WheelsetMotion, WheelsetTrack, DOF,
    PHI_S, PHI_W, Z_RL, Z_S, Z_W,
};
use super::track::wheel::solve_contact;
use super::track::{DiscreteTrack, SleeperState, StepPrediction, TrackError, TrackModel};

/// Words of [`DiscreteCoupling::scheme_state`].
pub const SCHEME_WORDS: usize = 9;

/// Cap on the chord Newton iterations of one step's wheelset solve.
pub const MAX_ITERATIONS: usize = 50;

/// The discrete track with what the wheelset's scheme carries from step to step.
#[derive(Debug, Clone)]
pub struct DiscreteCoupling {
    pub track: DiscreteTrack,
    /// The wheelset's accelerations `[z_w'', phi_w'']` at the current state.
    acceleration: [f64; 2],
    /// Contact loads at the current state, N.
    loads: [f64; 2],
    /// A saved track state (preallocated: [`Self::checkpoint`] allocates nothing).
    saved: Vec<f64>,
    saved_scheme: [f64; SCHEME_WORDS],
    /// The chord iteration's inverse Jacobian and the step it is for (kept across steps:
    /// `g` depends on the end state only weakly; refreshed when the iteration is slow).
    chord: Option<(f64, [[f64; 2]; 2])>,
}

impl PartialEq for DiscreteCoupling {
    fn eq(&self, other: &Self) -> bool {
        let mut a = vec![0.0; self.track.state_len()];
        let mut b = vec![0.0; other.track.state_len()];
        self.track.write_state(&mut a);
        if a.len() == b.len() {
            other.track.write_state(&mut b);
        }
        self.track.parameters() == other.track.parameters()
            && self.acceleration == other.acceleration
            && self.loads == other.loads
            && a == b
    }
}

/// The wheelset's end state of a step for the non-contact acceleration `g`.
struct Trial {
    q: [f64; 2],
    v: [f64; 2],
    loads: [f64; 2],
    acceleration: [f64; 2],
    /// `g_new - g`.
    residual: [f64; 2],
    /// The rail under each wheel, `w_0 - G N`, m.
    rail: [f64; 2],
}

/// The track's step for a communication step split into equal steps of `h`: the nominal
/// step when `h` is it up to the rounding of the times (a communication step that is a
/// multiple of it), else `h` rounded to 2^-24 relative. The track recomputes its step
/// coefficients (a pass over every mode and element, ~50 times a step's work) whenever the
/// step changes, and `(t_end - t) / n` differs in its last bits from one communication
/// step to the next; the 6e-8 relative change of the step is far below the scheme's error.
fn step_length(h: f64, nominal: f64) -> f64 {
    if (h - nominal).abs() <= 1e-9 * nominal {
        return nominal;
    }
    let bits = h.to_bits();
    let half = 1u64 << 28;
    f64::from_bits((bits + half) & !((half << 1) - 1))
}

fn track_error(time: f64, e: TrackError) -> crate::solver::SolverError {
    crate::solver::SolverError::Track {
        time,
        message: e.to_string(),
    }
}

impl DiscreteCoupling {
    /// Builds the track from `model`'s parameters and puts the system at rest at time `t`:
    /// the wheelset's static balance with the track's static flexibility under the wheels
    /// ([`TrackModel::static_flexibility`]), the track at rest under those loads
    /// ([`TrackModel::set_static`]). Sets `model.suspension_reference`; returns the state.
    ///
    /// The balance is the lumped model's equilibrium solve on a stand-in track with the
    /// same 2 x 2 static flexibility (in-phase `f_S = F_LL + F_LR`, anti-phase
    /// `f_A = F_LL - F_LR`; with `c = min(f_S, f_A)/2`: pads of `1/c`, ballast of
    /// `1/(f_S - c)`, ballast half distance `d_r sqrt((f_S - c)/(f_A - c))`): at rest the
    /// wheelset sees the track only through that flexibility.
    pub fn at_rest(model: &mut WheelsetTrack, t: f64) -> Result<(Self, State), ModelError> {
        let mut track = DiscreteTrack::new(model.parameters.discrete_track_parameters())?;
        let s = model.distance_rolled(t);
        let f = track.static_flexibility(s);
        let direct = 0.5 * (f[0][0] + f[1][1]);
        let cross = 0.5 * (f[0][1] + f[1][0]);
        let (f_s, f_a) = (direct + cross, direct - cross);
        if !(f_s > 0.0 && f_a > 0.0 && f_s.is_finite() && f_a.is_finite()) {
            return Err(ModelError::Equilibrium(format!(
                "the discrete track's static flexibility under the wheels (in-phase \
                 {f_s:.6e}, anti-phase {f_a:.6e} m/N) is not finite and positive"
            )));
        }
        // 1/k_p + 1/k_b = f_S and 1/k_p + (d_r/d_b)^2 / k_b = f_A with all three positive.
        let c = 0.5 * f_s.min(f_a);
        let mut stand_in = model.clone();
        let p = &mut stand_in.parameters;
        p.pad_stiffness = 1.0 / c;
        p.ballast_stiffness = 1.0 / (f_s - c);
        p.ballast_half_distance = p.rail_seat_half_distance / ((f_a - c) / (f_s - c)).sqrt();
        let equilibrium = static_equilibrium(&mut stand_in, t)?;
        model.suspension_reference = stand_in.suspension_reference;
        let forces = stand_in.forces(t, &equilibrium.state);
        let loads = forces.contact.map(|c| c.normal_force);
        track.set_static(s, loads)?;
        let saved = vec![0.0; track.state_len()];
        let mut coupling = Self {
            track,
            acceleration: [0.0; 2],
            loads,
            saved,
            saved_scheme: [0.0; SCHEME_WORDS],
            chord: None,
        };
        let mut state = equilibrium.state;
        coupling.mirror(&mut state);
        let rails = coupling.track.rail_under_wheels();
        let motion = WheelsetMotion::of(&state);
        let suspension = [model.inputs.suspension(0, t), model.inputs.suspension(1, t)];
        let inputs = model.contact_inputs(s);
        let sides = [0, 1].map(|i| {
            let rail = RailMotion {
                z: rails[i].displacement,
                v: rails[i].velocity,
            };
            model.wheel_side::<FoldedContact>(i, &motion, rail, inputs[i], suspension[i])
        });
        coupling.acceleration = model.wheelset_accelerations(motion.phi, &sides);
        Ok((coupling, state))
    }

    /// The coupling around a track built at rest, for a restore that sets the track's and
    /// the scheme's state next ([`Self::restore`]).
    pub fn from_track(track: DiscreteTrack) -> Self {
        let saved = vec![0.0; track.state_len()];
        Self {
            track,
            acceleration: [0.0; 2],
            loads: [0.0; 2],
            saved,
            saved_scheme: [0.0; SCHEME_WORDS],
            chord: None,
        }
    }

    /// Contact loads at the current state, N.
    pub fn loads(&self) -> [f64; 2] {
        self.loads
    }

    /// The sleeper nearest the wheels now.
    pub fn sleeper(&self) -> SleeperState {
        self.track.sleeper_nearest_wheels()
    }

    /// Writes the rail under each wheel and the nearest sleeper into the state's track
    /// entries.
    fn mirror(&self, x: &mut State) {
        self.mirror_rails(x);
        self.mirror_sleeper(x);
    }

    /// The rail under each wheel into the state.
    fn mirror_rails(&self, x: &mut State) {
        let rails = self.track.rail_under_wheels();
        for i in 0..2 {
            x[Z_RL + i] = rails[i].displacement;
            x[DOF + Z_RL + i] = rails[i].velocity;
        }
    }

    /// The nearest sleeper into the state (at the end of an advance: outputs only; one pass
    /// over the modes per part from the track's probe tables, kept for the support force).
    fn mirror_sleeper(&self, x: &mut State) {
        let sleeper = self.track.sleeper_nearest_wheels();
        x[Z_S] = sleeper.bounce;
        x[PHI_S] = sleeper.roll;
        x[DOF + Z_S] = sleeper.bounce_velocity;
        x[DOF + PHI_S] = sleeper.roll_velocity;
    }

    /// Saves the track and scheme state into the preallocated buffer (no allocation).
    pub fn checkpoint(&mut self) {
        self.track.write_state(&mut self.saved);
        self.saved_scheme = self.scheme_state();
    }

    /// Goes back to the last [`Self::checkpoint`].
    pub fn rollback(&mut self) -> Result<(), TrackError> {
        self.track.read_state(&self.saved)?;
        self.set_scheme(self.saved_scheme);
        Ok(())
    }

    /// The scheme's own state beyond the track's ([`SCHEME_WORDS`] words): wheelset
    /// accelerations, contact loads, the chord iteration's step (0: none) and inverse
    /// Jacobian, which the next step's rounding depends on.
    pub fn scheme_state(&self) -> [f64; SCHEME_WORDS] {
        let (h, j) = self.chord.unwrap_or((0.0, [[0.0; 2]; 2]));
        [
            self.acceleration[0],
            self.acceleration[1],
            self.loads[0],
            self.loads[1],
            h,
            j[0][0],
            j[0][1],
            j[1][0],
            j[1][1],
        ]
    }

    fn set_scheme(&mut self, w: [f64; SCHEME_WORDS]) {
        self.acceleration = [w[0], w[1]];
        self.loads = [w[2], w[3]];
        self.chord = (w[4] > 0.0).then_some((w[4], [[w[5], w[6]], [w[7], w[8]]]));
    }

    /// Restores [`Self::scheme_state`] and the track's state words.
    pub fn restore(
        &mut self,
        scheme: [f64; SCHEME_WORDS],
        track: &[f64],
    ) -> Result<(), TrackError> {
        if !scheme.iter().all(|v| v.is_finite()) {
            return Err(TrackError::Step(format!(
                "scheme state {scheme:?} is not finite"
            )));
        }
        self.track.read_state(track)?;
        self.set_scheme(scheme);
        Ok(())
    }

    /// The end state of the step for the non-contact acceleration `g`; `guess`: the loads
    /// the contact solve starts from (the last trial's in the step: they differ only as
    /// much as its `g`).
    #[allow(clippy::too_many_arguments)]
    fn trial(
        &self,
        model: &WheelsetTrack,
        prediction: &StepPrediction,
        start: &WheelsetMotion,
        h: f64,
        t_next: f64,
        s_next: f64,
        g: [f64; 2],
        guess: [f64; 2],
    ) -> Result<Trial, TrackError> {
        let e = model.contact_influence();
        let arms = [model.wheels[0].arm, model.wheels[1].arm];
        let c = 0.25 * h * h;
        let a0 = self.acceleration;
        let q0 = [start.z, start.phi];
        let v0 = [start.v, start.omega];
        // Non-contact part of the end position, then the contact points' compliance.
        let q_free = [0, 1].map(|k| q0[k] + h * v0[k] + c * (a0[k] + g[k]));
        let inputs = model.contact_inputs(s_next);
        let mut d = [0.0; 2];
        let mut a = prediction.compliance;
        let mut k_h = [0.0; 2];
        for i in 0..2 {
            let wheel_free = q_free[0] + arms[i] * q_free[1];
            d[i] = prediction.unloaded[i] - wheel_free - inputs[i];
            for (j, column) in e.iter().enumerate() {
                a[i][j] += c * (column[0] + arms[i] * column[1]);
            }
            k_h[i] = model.wheels[i].hertz.k_h;
        }
        let (loads, _) = solve_contact(k_h, d, a, guess)?;
        let contact = [0, 1].map(|k| e[0][k] * loads[0] + e[1][k] * loads[1]);
        let q = [0, 1].map(|k| q_free[k] + c * contact[k]);
        let v = [0, 1].map(|k| v0[k] + 0.5 * h * (a0[k] + g[k] + contact[k]));
        let motion = WheelsetMotion {
            z: q[0],
            phi: q[1],
            v: v[0],
            omega: v[1],
        };
        let rail = prediction.displacement(loads);
        let sides: [WheelSide<()>; 2] = [0, 1].map(|i| {
            let suspension = model.inputs.suspension(i, t_next);
            let rail = RailMotion { z: rail[i], v: 0.0 };
            model.wheel_side::<FoldedContact>(i, &motion, rail, inputs[i], suspension)
        });
        let acceleration = model.wheelset_accelerations(q[1], &sides);
        let normal = [sides[0].normal, sides[1].normal];
        let residual =
            [0, 1].map(|k| acceleration[k] - (e[0][k] * normal[0] + e[1][k] * normal[1]) - g[k]);
        Ok(Trial {
            q,
            v,
            loads,
            acceleration,
            residual,
            rail,
        })
    }

    /// One step of `h` s from `(t, x)` to `t_next` (the step's end time; `h` the nominal
    /// step, so that the track's step coefficients stay the same while the internal times
    /// round differently).
    pub fn step(
        &mut self,
        model: &WheelsetTrack,
        t_next: f64,
        h: f64,
        x: &mut State,
    ) -> Result<(), TrackError> {
        let s_next = model.distance_rolled(t_next);
        let prediction = self.track.prepare_step(h, s_next)?;
        let start = WheelsetMotion::of(x);
        // Non-contact acceleration at the start as the first guess.
        let e = model.contact_influence();
        let mut g = [0, 1]
            .map(|k| self.acceleration[k] - (e[0][k] * self.loads[0] + e[1][k] * self.loads[1]));
        let run = |g: [f64; 2], guess: [f64; 2]| {
            self.trial(model, &prediction, &start, h, t_next, s_next, g, guess)
        };
        let mut trial = run(g, self.loads)?;
        // Scale of the accelerations: gravity-like (the static load per mass) or larger.
        let scale = (e[0][0] * (self.loads[0].abs() + self.loads[1].abs()))
            .max(g[0].abs() + g[1].abs())
            .max(1.0);
        let tolerance = 1e-12 * scale;
        let mut jacobian_inverse = match self.chord {
            Some((step, j)) if step == h => Some(j),
            _ => None,
        };
        let mut converged = false;
        for iteration in 0..MAX_ITERATIONS {
            if iteration == 4 {
                // Slow with the kept Jacobian: a new one at the current iterate.
                jacobian_inverse = None;
            }
            let r = trial.residual;
            if r[0].abs().max(r[1].abs()) <= tolerance {
                converged = true;
                break;
            }
            let inverse = match jacobian_inverse {
                Some(j) => j,
                None => {
                    // dR/dg by forward differences (R = g_new(g) - g), once per step.
                    let mut j = [[0.0; 2]; 2];
                    for k in 0..2 {
                        let dg = 1e-6 * (g[k].abs() + 1.0);
                        let mut gk = g;
                        gk[k] += dg;
                        let rk = run(gk, trial.loads)?.residual;
                        for (row, value) in j.iter_mut().zip(rk.iter().zip(r.iter())) {
                            row[k] = (value.0 - value.1) / dg;
                        }
                    }
                    let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
                    let inverse = if det.is_finite() && det.abs() > 1e-12 {
                        [
                            [j[1][1] / det, -j[0][1] / det],
                            [-j[1][0] / det, j[0][0] / det],
                        ]
                    } else {
                        [[-1.0, 0.0], [0.0, -1.0]]
                    };
                    jacobian_inverse = Some(inverse);
                    inverse
                }
            };
            g = [0, 1].map(|k| g[k] - (inverse[k][0] * r[0] + inverse[k][1] * r[1]));
            trial = run(g, trial.loads)?;
        }
        self.chord = jacobian_inverse.map(|j| (h, j));
        if !converged {
            return Err(TrackError::Contact(format!(
                "the wheelset's step did not converge in {MAX_ITERATIONS} iterations \
                 (residual {:?} m/s^2)",
                trial.residual
            )));
        }
        self.track.finish_step(trial.loads)?;
        self.acceleration = trial.acceleration;
        self.loads = trial.loads;
        x[Z_W] = trial.q[0];
        x[PHI_W] = trial.q[1];
        x[DOF + Z_W] = trial.v[0];
        x[DOF + PHI_W] = trial.v[1];
        // The rail under the wheels is `w_0 - G N` (what the contact saw); its velocity
        // (summed in the commit's pass over the modes) is mirrored at the end of the
        // advance.
        x[Z_RL] = trial.rail[0];
        x[Z_RL + 1] = trial.rail[1];
        Ok(())
    }

    /// Advances `(t, x)` to `t_end` in `n` equal steps of `h = (t_end - t) / n`
    /// (`n` from the caller, checked against its cap; `nominal` the set track step). On
    /// error `(t, x)` stay at the last completed step.
    pub fn advance(
        &mut self,
        model: &WheelsetTrack,
        t: &mut f64,
        x: &mut State,
        t_end: f64,
        n: u64,
        nominal: f64,
    ) -> Result<(), crate::solver::SolverError> {
        let mut steps = || -> Result<(), crate::solver::SolverError> {
            let t0 = *t;
            let h = step_length((t_end - t0) / n as f64, nominal);
            for i in 0..n {
                let t_next = if i + 1 == n {
                    t_end
                } else {
                    (t0 + (i + 1) as f64 * h).min(t_end)
                };
                let mut next = *x;
                self.step(model, t_next, h, &mut next)
                    .map_err(|e| track_error(*t, e))?;
                if !next.iter().all(|v| v.is_finite()) {
                    return Err(crate::solver::SolverError::NonFiniteState { last_good_time: *t });
                }
                *x = next;
                *t = t_next;
            }
            Ok(())
        };
        let result = steps();
        // Also after a failed step: the state's track entries are those of its time.
        self.mirror(x);
        result
    }
}
