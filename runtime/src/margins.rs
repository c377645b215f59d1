//! Discrete-time stability margins of the controllers' gains at a control period `dt`: which
//! products of a gain and the period keep the sampled loop stable, so that a default (or a
//! user's override) can be checked against the arm it runs on before it runs.
//!
//! Every loop the controllers close is, per joint or per decoupled task row, one of two forms,
//! sampled at `dt` with the command held over the period (zero-order hold):
//!
//! - **First order**, `x_{k+1} = (1 - a) x_k` with `a = rate * dt` (a joint damping `c` on a
//!   joint of inertia `m`: `a = c dt / m`; the resolved-rate task loop, `a = K dt`; the
//!   virtual-state return of resolved-rate control, `a = g dt`; the rate guard's braking,
//!   `a = gain dt`). Stable for `0 <= a < 2`, without overshoot for `a <= 1`; with one period
//!   of command delay (the realistic plant's), `x_{k+1} = x_k - a x_{k-1}`, stable for `a < 1`.
//!   The bound used here is `a < 1`: stable with the delay, monotone without it.
//! - **Second order**, a unit mass under `u = -kp x - kv v` integrated semi-implicitly
//!   (`v += dt u`, `x += dt v`): the characteristic polynomial `z^2 - (2 - kv dt - kp dt^2) z +
//!   (1 - kv dt)` is inside the unit circle (Jury) iff `kv dt < 2` and
//!   `2 kv dt + kp dt^2 < 4`. The operational-space task loop acts on exactly this system (the
//!   law decouples the task into unit masses, `xdd = f*`, whatever the arm: its gains are
//!   arm-independent), and so does the joint velocity loop (computed torque,
//!   `kp = omega^2`, `kv = 2 omega`) and a virtual joint of inertia `m` under its stiffness and
//!   damping (`kp = k/m`, `kv = c/m`). The bound used here halves both (`kv dt < 1`,
//!   `2 kv dt + kp dt^2 < 2`), the margin for the one period of delay.
//!
//! The defaults of `vjoint-experiments` at 1 kHz and where they sit against these bounds:
//! `virtual-osc` `kp = 6400, kv = 160` (`omega = 0.08 / dt`; `kv dt = 0.16`, `2 kv dt + kp
//! dt^2 = 0.33`), `plain-osc` `kp = 400, kv = 40` (`kv dt = 0.04`), `virtual-osc`'s virtual
//! weight 50 (it scales `k`, `c` and the joint's own `M_vv` alike: the virtual joint's margins
//! are the spec's), the velocity loop `omega = 40 rad/s` (`2 omega dt =
//! 0.08`), the rate loop `K = 20 1/s` (`K dt = 0.02`, and `K <= omega / 2`, the cascade's
//! separation), the virtual return `g = 500 1/s` (`g dt = 0.5`), the null-space damping rate
//! `10 1/s` (`0.01`), the rate guard `400 1/s` (`0.4`).
//!
//! References: Franklin, Powell & Workman, *Digital Control of Dynamic Systems*, 3rd ed.,
//! 1998, section 4.5 (the Jury test); Åström & Wittenmark, *Computer-Controlled Systems*, 3rd
//! ed., 1997, chapter 3.

/// One gain against its discrete-time bound.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Margin {
    /// The gain's name as a user writes it (`kv`, `null_space_damping`, ...).
    pub gain: &'static str,
    /// The real joint (index in spec order) or virtual joint (chain index) it concerns, if any.
    pub joint: Option<usize>,
    /// The dimensionless product the bound is on (`kv dt`, `c dt / m`, ...).
    pub value: f64,
    /// The largest stable value of that product (see the module docs).
    pub bound: f64,
    /// What the product is and why the bound, in words (`"c dt / M_jj: joint damping over
    /// one period"`).
    pub why: &'static str,
}

impl Margin {
    /// Whether the gain is within its bound (a non-finite value is not).
    pub fn holds(&self) -> bool {
        self.value.is_finite() && self.value >= 0.0 && self.value <= self.bound
    }

    /// `bound / value`: how many times the gain could grow before the loop goes unstable
    /// (infinite for a zero gain).
    pub fn factor(&self) -> f64 {
        if self.value > 0.0 {
            self.bound / self.value
        } else {
            f64::INFINITY
        }
    }
}

/// Bound on a first-order loop's `rate * dt` (see the module docs).
pub const FIRST_ORDER_BOUND: f64 = 1.0;
/// Bound on a second-order loop's `kv dt` (half the Jury bound of 2).
pub const DAMPING_BOUND: f64 = 1.0;
/// Bound on a second-order loop's `2 kv dt + kp dt^2` (half the Jury bound of 4).
pub const COMBINED_BOUND: f64 = 2.0;

/// A first-order loop of rate `rate` (1/s): `rate * dt` against [`FIRST_ORDER_BOUND`].
pub fn first_order(gain: &'static str, rate: f64, dt: f64, why: &'static str) -> Margin {
    Margin {
        gain,
        joint: None,
        value: rate * dt,
        bound: FIRST_ORDER_BOUND,
        why,
    }
}

/// A joint damping `c` (N m s/rad or N s/m) on joint `joint` whose smallest diagonal inertia
/// is `inertia`: `c dt / inertia` against [`FIRST_ORDER_BOUND`].
pub fn joint_damping(gain: &'static str, joint: usize, c: f64, inertia: f64, dt: f64) -> Margin {
    Margin {
        gain,
        joint: Some(joint),
        value: if inertia > 0.0 {
            c * dt / inertia
        } else if c == 0.0 {
            0.0
        } else {
            f64::INFINITY
        },
        bound: FIRST_ORDER_BOUND,
        why: "c dt / M_jj: the joint's velocity decays by that fraction of itself per period",
    }
}

/// A unit mass under `-kp x - kv v`, sampled at `dt`: `[kv dt, 2 kv dt + kp dt^2]` against
/// [`DAMPING_BOUND`] and [`COMBINED_BOUND`]. `kp_name`, `kv_name` name the gains.
pub fn second_order(
    kp_name: &'static str,
    kv_name: &'static str,
    kp: f64,
    kv: f64,
    dt: f64,
) -> [Margin; 2] {
    [
        Margin {
            gain: kv_name,
            joint: None,
            value: kv * dt,
            bound: DAMPING_BOUND,
            why: "kv dt: the sampled loop's damping pole 1 - kv dt",
        },
        Margin {
            gain: kp_name,
            joint: None,
            value: 2.0 * kv * dt + kp * dt * dt,
            bound: COMBINED_BOUND,
            why: "2 kv dt + kp dt^2: the Jury condition at z = -1 of the sampled loop",
        },
    ]
}

/// A virtual joint (chain index `joint`) of inertia `inertia` (its diagonal entry of the
/// augmented mass matrix) under its stiffness `k` and damping `c`, integrated by the
/// controller at `dt` ([`second_order`] with `k / inertia`, `c / inertia`).
pub fn virtual_joint(joint: usize, k: f64, c: f64, inertia: f64, dt: f64) -> [Margin; 2] {
    let mut m = if inertia > 0.0 {
        second_order("stiffness", "damping", k / inertia, c / inertia, dt)
    } else {
        second_order("stiffness", "damping", f64::INFINITY, f64::INFINITY, dt)
    };
    for x in m.iter_mut() {
        x.joint = Some(joint);
    }
    m
}

/// The first margin that does not hold, if any.
pub fn first_unstable(margins: &[Margin]) -> Option<&Margin> {
    margins.iter().find(|m| !m.holds())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The bounds against a direct simulation of the sampled loops: from a unit position and
    /// velocity (both modes excited, also with `kp = 0`), the state stays within a few times
    /// its start (it grows without end past a bound).
    fn second_order_stays_bounded(kp: f64, kv: f64, dt: f64) -> bool {
        let (mut x, mut v) = (1.0f64, 1.0f64);
        for _ in 0..20000 {
            v += dt * (-kp * x - kv * v);
            x += dt * v;
        }
        x.abs() + v.abs() < 10.0
    }

    #[test]
    fn the_jury_bounds_match_the_simulated_loop() {
        let dt = 1e-3;
        // Inside the halved bounds: bounded; past the full Jury bound: unbounded.
        for &(kp, kv) in &[(400.0, 40.0), (1600.0, 80.0), (0.0, 900.0)] {
            assert!(
                second_order("kp", "kv", kp, kv, dt)
                    .iter()
                    .all(Margin::holds)
            );
            assert!(second_order_stays_bounded(kp, kv, dt));
        }
        // kv dt = 2.1 > 2: the damping pole leaves the unit circle.
        assert!(!second_order_stays_bounded(0.0, 2100.0, dt));
        assert!(!second_order("kp", "kv", 0.0, 2100.0, dt)[0].holds());
        // kp dt^2 = 4.1 > 4 with kv = 0.
        assert!(!second_order_stays_bounded(4.1e6, 0.0, dt));
        assert!(!second_order("kp", "kv", 4.1e6, 0.0, dt)[1].holds());
    }

    #[test]
    fn the_light_wrist_of_the_issue_is_named() {
        // c = 2 N m s/rad on M_jj = 8e-4 kg m^2 at 1 kHz: c dt / M_jj = 2.5.
        let m = joint_damping("null_space_damping", 5, 2.0, 8e-4, 1e-3);
        assert!(!m.holds());
        assert!((m.value - 2.5).abs() < 1e-12);
        // The first-order loop it stands for diverges past 2 (and with a period of delay past 1).
        let mut v = 1.0f64;
        for _ in 0..100 {
            v -= m.value * v;
        }
        assert!(v.abs() > 1.0);
        // A rate of 10 1/s times M_jj is 0.01 whatever M_jj.
        assert!(joint_damping("rate", 5, 10.0 * 8e-4, 8e-4, 1e-3).holds());
    }
}
