//! The faer reference (`vjoint-reference`) behind the [`Robot`] trait: the
//! independent route to every kernel, so that a controller can run on either and the two be
//! compared, and so that robots without generated kernels can be controlled at all.
//!
//! Unlike the generated kernels this allocates (faer, dynamic sizes) and is much slower; it is
//! for tests, simulation and offline tools, not a real-time loop.

use std::boxed::Box;
use std::fmt;
use std::string::String;

use vjoint_model::{ChainJoint, Model};
use vjoint_reference as reference;

use vjoint_runtime::{KernelError, Robot, RobotInfo, TwistRow};

/// The const dimensions asked for do not match the model.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DimensionMismatch {
    /// `(N, D, M)` asked for.
    pub expected: (usize, usize, usize),
    /// `(n, n + v, m)` of the model.
    pub found: (usize, usize, usize),
}

impl fmt::Display for DimensionMismatch {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "ReferenceRobot<{}, {}, {}> does not fit a model with {} real joints, {} chain joints \
             and {} task rows",
            self.expected.0,
            self.expected.1,
            self.expected.2,
            self.found.0,
            self.found.1,
            self.found.2
        )
    }
}

impl std::error::Error for DimensionMismatch {}

/// A [`vjoint_model::Model`] evaluated by the faer reference, as a [`Robot`].
#[derive(Clone, Debug)]
pub struct ReferenceRobot<const N: usize, const D: usize, const M: usize> {
    model: Model,
    info: RobotInfo<N, D, M>,
}

fn leak(s: &str) -> &'static str {
    // RobotInfo holds 'static names (the generated robots' are constants); a reference robot
    // is built a handful of times per process, so leaking its few names is harmless.
    Box::leak(String::from(s).into_boxed_str())
}

fn limit(x: Option<f64>, none: f64) -> f64 {
    x.unwrap_or(none)
}

impl<const N: usize, const D: usize, const M: usize> ReferenceRobot<N, D, M> {
    /// Wrap `model`.
    ///
    /// # Errors
    /// [`DimensionMismatch`] unless `N`, `D`, `M` are the model's real joints, chain length
    /// and task rows.
    pub fn new(model: &Model) -> Result<Self, DimensionMismatch> {
        let found = (model.n_real(), model.dof(), model.task_dim());
        if found != (N, D, M) {
            return Err(DimensionMismatch {
                expected: (N, D, M),
                found,
            });
        }
        let mut joint_names = [""; D];
        let mut is_virtual = [false; D];
        let mut virtual_stiffness = [0.0; D];
        let mut virtual_damping = [0.0; D];
        let mut real_index = [0; N];
        for (k, j) in model.chain.iter().enumerate() {
            joint_names[k] = leak(model.joint_name(*j));
            match *j {
                ChainJoint::Real(i) => real_index[i] = k,
                ChainJoint::Virtual(i) => {
                    let v = &model.virtual_joints[i];
                    is_virtual[k] = true;
                    virtual_stiffness[k] = v.stiffness;
                    virtual_damping[k] = v.damping;
                }
            }
        }
        let mut task_rows = [TwistRow::X; M];
        for (t, r) in task_rows.iter_mut().zip(&model.task_rows) {
            *t = *r;
        }
        let mut velocity_limit = [f64::INFINITY; N];
        let mut effort_limit = [f64::INFINITY; N];
        let mut position_lower = [f64::NEG_INFINITY; N];
        let mut position_upper = [f64::INFINITY; N];
        for (i, j) in model.joints.iter().enumerate() {
            velocity_limit[i] = limit(j.limits.velocity, f64::INFINITY);
            effort_limit[i] = limit(j.limits.effort, f64::INFINITY);
            if let Some([lo, hi]) = j.limits.position {
                position_lower[i] = lo;
                position_upper[i] = hi;
            }
        }
        let info = RobotInfo {
            name: leak(&model.name),
            joint_names,
            is_virtual,
            real_index,
            task_rows,
            gravity: model.gravity,
            virtual_stiffness,
            virtual_damping,
            velocity_limit,
            effort_limit,
            position_lower,
            position_upper,
        };
        Ok(ReferenceRobot {
            model: model.clone(),
            info,
        })
    }

    /// The model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    fn q(&self, q: &[f64; N]) -> std::vec::Vec<f64> {
        self.model.augment(q, 0.0)
    }
}

fn mat<const R: usize, const C: usize>(m: &[std::vec::Vec<f64>]) -> [[f64; C]; R] {
    let mut out = [[0.0; C]; R];
    for (orow, row) in out.iter_mut().zip(m) {
        *orow = vector(row);
    }
    out
}

fn vector<const K: usize>(v: &[f64]) -> [f64; K] {
    let mut out = [0.0; K];
    for (o, &x) in out.iter_mut().zip(v) {
        *o = x;
    }
    out
}

impl<const N: usize, const D: usize, const M: usize> Robot<N, D, M> for ReferenceRobot<N, D, M> {
    fn info(&self) -> &RobotInfo<N, D, M> {
        &self.info
    }
    fn pose(&self, q: &[f64; N]) -> [[f64; 4]; 4] {
        mat(&reference::to_rows(&reference::pose(
            &self.model,
            &self.q(q),
        )))
    }
    fn jacobian(&self, q: &[f64; N]) -> [[f64; D]; M] {
        mat(&reference::to_rows(&reference::task_jacobian(
            &self.model,
            &self.q(q),
        )))
    }
    fn mass_matrix(&self, q: &[f64; N]) -> [[f64; D]; D] {
        mat(&reference::to_rows(&reference::mass_matrix(
            &self.model,
            &self.q(q),
        )))
    }
    fn gravity(&self, q: &[f64; N]) -> [f64; D] {
        vector(&reference::gravity_torques(&self.model, &self.q(q)))
    }
    fn bias(&self, q: &[f64; N], qd: &[f64; D]) -> [f64; D] {
        vector(&reference::bias_torques(&self.model, &self.q(q), qd))
    }
    fn jdot_qdot(&self, q: &[f64; N], qd: &[f64; D]) -> [f64; M] {
        vector(&reference::jdot_qdot(&self.model, &self.q(q), qd))
    }
    fn operational_space_inertia(&self, q: &[f64; N]) -> Result<[[f64; M]; M], KernelError> {
        if !q.iter().all(|x| x.is_finite()) {
            return Err(KernelError::NonFiniteInput);
        }
        match reference::lambda(&self.model, &self.q(q)) {
            Ok(l) => Ok(mat(&reference::to_rows(&l))),
            Err(reference::InverseError::NotPositiveDefinite { index }) => {
                Err(KernelError::NotPositiveDefinite { index })
            }
            Err(reference::InverseError::RankDeficient { row }) => {
                Err(KernelError::RankDeficient { row })
            }
        }
    }
}
