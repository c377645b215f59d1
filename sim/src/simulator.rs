//! A simulator of the REAL arm: virtual joints do not exist here.
//!
//! `M(q) qdd + b(q, qd) + g(q) + F_v qd = tau`, integrated with a fixed step (default 1 ms,
//! classic RK4; semi-implicit Euler available), with optional viscous friction `F_v`,
//! Gaussian sensor noise on the measured `q`, `qd`, and a torque-command delay of whole steps.
//!
//! The default plant, [`ReferencePlant`], evaluates `M` (CRBA) and `b + g` (RNEA) with the faer
//! reference on the model without its virtual joints, while the controllers run on the
//! generated kernels: the two sides of every simulation come from independent code.
//! [`RobotPlant`] puts any [`Robot`] (its real blocks) behind the same interface, and
//! [`GeneratedPlant`] a robot without virtual joints integrated with its forward-dynamics
//! kernel.
//!
//! Stiffness: the PUMA's reflected rotor inertias make the joint-space dynamics mild (the
//! fastest free mode is far below 1 kHz); the stiffest part of a closed loop is the controller
//! gain, and RK4 at 1 ms is stable for `omega dt` up to about 2.8.

use std::collections::VecDeque;
use std::fmt;

use vjoint_model::Model;
use vjoint_reference as reference;

use vjoint_runtime::Robot;
use vjoint_runtime::control::{self, ArmState, ControlOutput, Controller, TaskTarget};
use vjoint_runtime::linalg::{self, Ldlt};

/// The dynamics of a real arm with `N` joints.
pub trait Plant<const N: usize> {
    /// Mass matrix `M(q)` (`N x N`).
    fn mass(&self, q: &[f64; N]) -> [[f64; N]; N];
    /// `b(q, qd) + g(q)` (`N`).
    fn nonlinear(&self, q: &[f64; N], qd: &[f64; N]) -> [f64; N];
    /// Control-point pose (4 x 4, base frame).
    fn pose(&self, q: &[f64; N]) -> [[f64; 4]; 4];
    /// Kinetic plus potential energy (J), if known.
    fn energy(&self, _q: &[f64; N], _qd: &[f64; N]) -> Option<f64> {
        None
    }
    /// Joint accelerations `qdd = M(q)^-1 (tau - b - g)` for the net joint torque `tau`
    /// (friction already subtracted); `None` if `M` is not positive definite. The default
    /// factors [`Plant::mass`] with the runtime's `Ldlt` (absolute pivot floor 1e-14) and
    /// subtracts [`Plant::nonlinear`]; [`GeneratedPlant`] overrides it with the robot's
    /// forward-dynamics kernel.
    fn acceleration(&self, q: &[f64; N], qd: &[f64; N], tau: &[f64; N]) -> Option<[f64; N]> {
        let m = self.mass(q);
        let nl = self.nonlinear(q, qd);
        let f = Ldlt::factor(&m, 1e-14).ok()?;
        let mut rhs = [0.0; N];
        for i in 0..N {
            rhs[i] = tau[i] - nl[i];
        }
        Some(f.solve(&rhs))
    }
}

/// A boxed plant is a plant (to choose the plant at run time).
impl<const N: usize, P: Plant<N> + ?Sized> Plant<N> for Box<P> {
    fn mass(&self, q: &[f64; N]) -> [[f64; N]; N] {
        (**self).mass(q)
    }
    fn nonlinear(&self, q: &[f64; N], qd: &[f64; N]) -> [f64; N] {
        (**self).nonlinear(q, qd)
    }
    fn pose(&self, q: &[f64; N]) -> [[f64; 4]; 4] {
        (**self).pose(q)
    }
    fn energy(&self, q: &[f64; N], qd: &[f64; N]) -> Option<f64> {
        (**self).energy(q, qd)
    }
    fn acceleration(&self, q: &[f64; N], qd: &[f64; N], tau: &[f64; N]) -> Option<[f64; N]> {
        (**self).acceleration(q, qd, tau)
    }
}

/// The faer reference on a model's real arm (its virtual joints removed).
#[derive(Clone, Debug)]
pub struct ReferencePlant<const N: usize> {
    model: Model,
}

/// The model does not have `N` real joints.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct WrongJointCount {
    /// `N`.
    pub expected: usize,
    /// The model's real joints.
    pub found: usize,
}

impl fmt::Display for WrongJointCount {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "plant of {} joints for a model with {}",
            self.expected, self.found
        )
    }
}

impl std::error::Error for WrongJointCount {}

impl<const N: usize> ReferencePlant<N> {
    /// The real arm of `model`.
    ///
    /// # Errors
    /// [`WrongJointCount`] unless the model has `N` real joints.
    pub fn new(model: &Model) -> Result<Self, WrongJointCount> {
        if model.n_real() != N {
            return Err(WrongJointCount {
                expected: N,
                found: model.n_real(),
            });
        }
        Ok(ReferencePlant {
            model: model.without_virtual_joints(),
        })
    }
}

fn to_array<const K: usize>(v: &[f64]) -> [f64; K] {
    let mut out = [0.0; K];
    for (o, &x) in out.iter_mut().zip(v) {
        *o = x;
    }
    out
}

impl<const N: usize> Plant<N> for ReferencePlant<N> {
    fn mass(&self, q: &[f64; N]) -> [[f64; N]; N] {
        let m = reference::to_rows(&reference::mass_matrix(&self.model, q));
        let mut out = [[0.0; N]; N];
        for (o, r) in out.iter_mut().zip(&m) {
            *o = to_array(r);
        }
        out
    }
    fn nonlinear(&self, q: &[f64; N], qd: &[f64; N]) -> [f64; N] {
        to_array(&reference::inverse_dynamics(&self.model, q, qd, &[0.0; N]))
    }
    fn pose(&self, q: &[f64; N]) -> [[f64; 4]; 4] {
        let p = reference::to_rows(&reference::pose(&self.model, q));
        let mut out = [[0.0; 4]; 4];
        for (o, r) in out.iter_mut().zip(&p) {
            *o = to_array(r);
        }
        out
    }
    fn energy(&self, q: &[f64; N], qd: &[f64; N]) -> Option<f64> {
        Some(
            reference::kinetic_energy(&self.model, q, qd)
                + reference::potential_energy(&self.model, q),
        )
    }
}

/// Any [`Robot`]'s real blocks as a plant (e.g. the generated kernels, to cross-check the
/// reference plant). `D`, `M`: the robot's chain and task sizes.
#[derive(Clone, Copy, Debug)]
pub struct RobotPlant<R, const D: usize, const M: usize>(pub R);

impl<const N: usize, const D: usize, const M: usize, R: Robot<N, D, M>> Plant<N>
    for RobotPlant<R, D, M>
{
    fn mass(&self, q: &[f64; N]) -> [[f64; N]; N] {
        control::real_block(&self.0.info().real_index, &self.0.mass_matrix(q))
    }
    fn nonlinear(&self, q: &[f64; N], qd: &[f64; N]) -> [f64; N] {
        let ri = &self.0.info().real_index;
        let qd_aug = control::augment(ri, qd, &[0.0; D]);
        let mut out = control::real_rows(ri, &self.0.bias(q, &qd_aug));
        for (o, x) in out
            .iter_mut()
            .zip(control::real_rows(ri, &self.0.gravity(q)))
        {
            *o += x;
        }
        out
    }
    fn pose(&self, q: &[f64; N]) -> [[f64; 4]; 4] {
        self.0.pose(q)
    }
}

/// A robot without virtual joints (`D = N`, e.g. the generated `puma560_plain`) as the plant,
/// integrated with its own forward-dynamics kernel ([`Robot::forward_dynamics`]: for a
/// generated robot one straight-line function, `b + g` by Newton-Euler and an unrolled
/// `L D L^T` of M) instead of `M`, `b + g` and a runtime factorisation. Faster than
/// [`ReferencePlant`], but no longer independent of the controller's code: the reference stays
/// the default. `M`: the robot's task rows.
#[derive(Clone, Copy, Debug)]
pub struct GeneratedPlant<R, const M: usize>(pub R);

impl<const N: usize, const M: usize, R: Robot<N, N, M>> Plant<N> for GeneratedPlant<R, M> {
    fn mass(&self, q: &[f64; N]) -> [[f64; N]; N] {
        self.0.mass_matrix(q)
    }
    fn nonlinear(&self, q: &[f64; N], qd: &[f64; N]) -> [f64; N] {
        let (b, g) = (self.0.bias(q, qd), self.0.gravity(q));
        let mut out = [0.0; N];
        for i in 0..N {
            out[i] = b[i] + g[i];
        }
        out
    }
    fn pose(&self, q: &[f64; N]) -> [[f64; 4]; 4] {
        self.0.pose(q)
    }
    fn acceleration(&self, q: &[f64; N], qd: &[f64; N], tau: &[f64; N]) -> Option<[f64; N]> {
        self.0.forward_dynamics(q, qd, tau).ok()
    }
}

/// Fixed-step integration method.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Integrator {
    /// Classic fourth-order Runge-Kutta (4 dynamics evaluations per step).
    #[default]
    Rk4,
    /// Semi-implicit (symplectic) Euler: `qd += dt qdd(q, qd)`, then `q += dt qd`.
    SemiImplicitEuler,
}

/// Sensor noise: independent Gaussian noise on each measured `q` and `qd` entry.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorNoise {
    /// Standard deviation on positions (rad or m).
    pub q_std: f64,
    /// Standard deviation on velocities.
    pub qd_std: f64,
    /// PRNG seed (xorshift64*; deterministic).
    pub seed: u64,
}

/// The mass matrix of the plant was not positive definite (bad model or state).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimError {
    /// Simulated time of the failure (s).
    pub t: f64,
}

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "the plant's mass matrix is not positive definite at t = {} s",
            self.t
        )
    }
}

impl std::error::Error for SimError {}

/// The real arm, its state and the simulation options.
#[derive(Clone, Debug)]
pub struct Simulator<const N: usize, P> {
    /// The dynamics.
    pub plant: P,
    /// True joint positions.
    pub q: [f64; N],
    /// True joint velocities.
    pub qd: [f64; N],
    /// Simulated time (s).
    pub t: f64,
    /// Step (s), default 1e-3.
    pub dt: f64,
    /// Integration method, default RK4.
    pub integrator: Integrator,
    /// Viscous friction per joint (N m s/rad), default 0.
    pub friction: [f64; N],
    /// Sensor noise, default none.
    pub noise: Option<SensorNoise>,
    /// Torque-command delay in steps, default 0.
    pub delay_steps: usize,
    /// Joint limits whose crossings [`Simulator::crossings`] reports (default none). The
    /// simulated arm has no stops: a crossing is reported, not prevented, as a real arm's
    /// limit switches and reflexes would see it.
    pub limits: Option<JointLimits<N>>,
    pending: VecDeque<[f64; N]>,
    rng: u64,
}

/// The position and velocity limits of the real joints (a non-finite bound is none).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointLimits<const N: usize> {
    /// Lower position limit per joint (rad or m).
    pub lower: [f64; N],
    /// Upper position limit per joint.
    pub upper: [f64; N],
    /// Velocity limit per joint (|qd| above it is a crossing).
    pub velocity: [f64; N],
}

/// Which limit a joint crossed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LimitKind {
    /// Below its lower position limit.
    Lower,
    /// Above its upper position limit.
    Upper,
    /// Faster than its velocity limit.
    Velocity,
}

/// A joint past one of its limits at one instant of the true state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LimitCrossing {
    /// Time (s).
    pub t: f64,
    /// Real joint index (spec order).
    pub joint: usize,
    /// Which limit.
    pub kind: LimitKind,
    /// The joint's position, or |rate|.
    pub value: f64,
    /// The limit it crossed.
    pub limit: f64,
}

impl fmt::Display for LimitCrossing {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let what = match self.kind {
            LimitKind::Lower => "below its lower position limit",
            LimitKind::Upper => "above its upper position limit",
            LimitKind::Velocity => "faster than its velocity limit",
        };
        write!(
            f,
            "joint {} {what} at t = {:.3} s ({:.4} against {:.4})",
            self.joint + 1,
            self.t,
            self.value,
            self.limit
        )
    }
}

impl<const N: usize> JointLimits<N> {
    /// The limits `state` is past at time `t`, joint by joint (position before velocity).
    pub fn crossings(&self, t: f64, q: &[f64; N], qd: &[f64; N]) -> Vec<LimitCrossing> {
        let mut out = Vec::new();
        for i in 0..N {
            let at = |kind, value, limit| LimitCrossing {
                t,
                joint: i,
                kind,
                value,
                limit,
            };
            if q[i] < self.lower[i] {
                out.push(at(LimitKind::Lower, q[i], self.lower[i]));
            } else if q[i] > self.upper[i] {
                out.push(at(LimitKind::Upper, q[i], self.upper[i]));
            }
            if qd[i].abs() > self.velocity[i] {
                out.push(at(LimitKind::Velocity, qd[i].abs(), self.velocity[i]));
            }
        }
        out
    }
}

/// One closed-loop sample, passed to the observer of [`Simulator::run`].
#[derive(Clone, Copy, Debug)]
pub struct Sample<'a, const N: usize> {
    /// Time at the start of the step (s).
    pub t: f64,
    /// True state at that time.
    pub state: &'a ArmState<N>,
    /// The target used.
    pub target: &'a TaskTarget,
    /// The controller's output.
    pub output: &'a ControlOutput<N>,
    /// True control-point pose (plant kinematics).
    pub pose: [[f64; 4]; 4],
}

impl<const N: usize, P: Plant<N>> Simulator<N, P> {
    /// At rest at `q0`, 1 ms RK4, no friction, noise or delay.
    pub fn new(plant: P, q0: [f64; N]) -> Self {
        Simulator {
            plant,
            q: q0,
            qd: [0.0; N],
            t: 0.0,
            dt: 1e-3,
            integrator: Integrator::Rk4,
            friction: [0.0; N],
            noise: None,
            delay_steps: 0,
            limits: None,
            pending: VecDeque::new(),
            rng: 0,
        }
    }

    /// Report crossings of `limits` ([`Simulator::crossings`]).
    pub fn with_limits(mut self, limits: JointLimits<N>) -> Self {
        self.limits = Some(limits);
        self
    }

    /// The limits the true state is past now (none without [`Simulator::limits`]).
    pub fn crossings(&self) -> Vec<LimitCrossing> {
        match &self.limits {
            Some(l) => l.crossings(self.t, &self.q, &self.qd),
            None => Vec::new(),
        }
    }

    /// Set sensor noise (and seed the generator).
    pub fn with_noise(mut self, noise: SensorNoise) -> Self {
        self.rng = noise.seed.max(1);
        self.noise = Some(noise);
        self
    }

    /// The true state.
    pub fn state(&self) -> ArmState<N> {
        ArmState {
            q: self.q,
            qd: self.qd,
            wrench: [0.0; 6],
        }
    }

    fn gaussian(&mut self) -> f64 {
        // xorshift64* then Box-Muller.
        let mut next = || {
            self.rng ^= self.rng >> 12;
            self.rng ^= self.rng << 25;
            self.rng ^= self.rng >> 27;
            let x = self.rng.wrapping_mul(0x2545_f491_4f6c_dd1d);
            ((x >> 11) as f64 + 0.5) / (1u64 << 53) as f64
        };
        let (u1, u2) = (next(), next());
        libm::sqrt(-2.0 * libm::log(u1)) * libm::cos(2.0 * core::f64::consts::PI * u2)
    }

    /// The state as the sensors report it (with noise if configured).
    pub fn measure(&mut self) -> ArmState<N> {
        let mut s = self.state();
        if let Some(n) = self.noise {
            for i in 0..N {
                s.q[i] += n.q_std * self.gaussian();
                s.qd[i] += n.qd_std * self.gaussian();
            }
        }
        s
    }

    /// Kinetic plus potential energy of the true state, if the plant knows it.
    pub fn energy(&self) -> Option<f64> {
        self.plant.energy(&self.q, &self.qd)
    }

    /// True control-point pose.
    pub fn pose(&self) -> [[f64; 4]; 4] {
        self.plant.pose(&self.q)
    }

    fn qdd(&self, q: &[f64; N], qd: &[f64; N], tau: &[f64; N]) -> Result<[f64; N], SimError> {
        let mut net = [0.0; N];
        for i in 0..N {
            net[i] = tau[i] - self.friction[i] * qd[i];
        }
        self.plant
            .acceleration(q, qd, &net)
            .ok_or(SimError { t: self.t })
    }

    /// Apply `tau` (after the configured delay) for one step.
    ///
    /// # Errors
    /// [`SimError`] if the plant's mass matrix is not positive definite.
    pub fn step(&mut self, tau: &[f64; N]) -> Result<(), SimError> {
        if self.pending.is_empty() {
            for _ in 0..self.delay_steps {
                self.pending.push_back(*tau);
            }
        }
        self.pending.push_back(*tau);
        let applied = self.pending.pop_front().unwrap_or(*tau);
        let dt = self.dt;
        match self.integrator {
            Integrator::SemiImplicitEuler => {
                let a = self.qdd(&self.q, &self.qd, &applied)?;
                for i in 0..N {
                    self.qd[i] += dt * a[i];
                    self.q[i] += dt * self.qd[i];
                }
            }
            Integrator::Rk4 => {
                let (q0, v0) = (self.q, self.qd);
                let shift = |x: &[f64; N], d: &[f64; N], h: f64| {
                    let mut o = *x;
                    for i in 0..N {
                        o[i] += h * d[i];
                    }
                    o
                };
                let a1 = self.qdd(&q0, &v0, &applied)?;
                let (q2, v2) = (shift(&q0, &v0, 0.5 * dt), shift(&v0, &a1, 0.5 * dt));
                let a2 = self.qdd(&q2, &v2, &applied)?;
                let (q3, v3) = (shift(&q0, &v2, 0.5 * dt), shift(&v0, &a2, 0.5 * dt));
                let a3 = self.qdd(&q3, &v3, &applied)?;
                let (q4, v4) = (shift(&q0, &v3, dt), shift(&v0, &a3, dt));
                let a4 = self.qdd(&q4, &v4, &applied)?;
                for i in 0..N {
                    self.q[i] = q0[i] + dt / 6.0 * (v0[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]);
                    self.qd[i] = v0[i] + dt / 6.0 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i]);
                }
            }
        }
        self.t += dt;
        Ok(())
    }

    /// Closed loop: `steps` simulation steps, the controller running every `control_every`
    /// steps (1: at the simulation rate, 1 kHz by default) on the measured state, its torque
    /// held in between. `target(t)` gives the desired task; `observe` sees every control step.
    /// The controller must produce torques (wrap a velocity controller in
    /// [`vjoint_runtime::VelocityToTorque`]).
    ///
    /// # Errors
    /// [`SimError`] from [`Simulator::step`].
    #[allow(clippy::too_many_arguments)]
    pub fn run<const D: usize, const M: usize, R, C>(
        &mut self,
        robot: &R,
        controller: &C,
        ws: &mut C::Workspace,
        steps: usize,
        control_every: usize,
        mut target: impl FnMut(f64) -> TaskTarget,
        mut observe: impl FnMut(&Sample<'_, N>),
    ) -> Result<(), SimError>
    where
        R: Robot<N, D, M>,
        C: Controller<N, D, M>,
    {
        let every = control_every.max(1);
        let mut tau = [0.0; N];
        for k in 0..steps {
            if k % every == 0 {
                let measured = self.measure();
                let tgt = target(self.t);
                let out = controller.step(robot, ws, &measured, &tgt);
                tau = out.command;
                let truth = self.state();
                observe(&Sample {
                    t: self.t,
                    state: &truth,
                    target: &tgt,
                    output: &out,
                    pose: self.pose(),
                });
            }
            self.step(&tau)?;
        }
        Ok(())
    }
}

/// Position error norm (m) between a 4 x 4 pose and a target.
pub fn position_error(pose: &[[f64; 4]; 4], target: &TaskTarget) -> f64 {
    let e = [
        target.position[0] - pose[0][3],
        target.position[1] - pose[1][3],
        target.position[2] - pose[2][3],
    ];
    linalg::norm(&e)
}
