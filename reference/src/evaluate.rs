//! Everything at once for one real configuration, as row-major nested `Vec`s (the CLI's
//! `vjoint eval` prints it as JSON).

use serde::Serialize;
use vjoint_model::Model;

use crate::convert::to_rows;
use crate::crba::mass_matrix;
use crate::jacobian::task_jacobian;
use crate::jdot::jdot_qdot;
use crate::kinematics::pose;
use crate::operational::lambda_from;
use crate::rnea::{bias_torques, gravity_torques};

/// All reference quantities at `q = augment(q_real, 0)`, `qd = augment(qd_real, 0)`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Evaluation {
    /// Names of the augmented chain joints, chain order (n+v).
    pub joints: Vec<String>,
    /// Names of the task rows (`x y z rx ry rz` subset), task order (m).
    pub task_rows: Vec<String>,
    /// 4x4 pose of the control point in the base frame.
    pub pose: Vec<Vec<f64>>,
    /// Task Jacobian `J`, m x (n+v).
    pub jacobian: Vec<Vec<f64>>,
    /// Mass matrix `M`, (n+v) x (n+v).
    pub mass: Vec<Vec<f64>>,
    /// Gravity torques `g(q)`, n+v.
    pub gravity: Vec<f64>,
    /// Coriolis/centrifugal torques `b(q, qd) = C(q, qd) qd`, n+v.
    pub bias: Vec<f64>,
    /// `Jdot qd` on the task rows, m.
    pub jdot_qdot: Vec<f64>,
    /// `Lambda = (J M^-1 J^T)^-1`, m x m; `None` where `J M^-1 J^T` is singular.
    pub lambda: Option<Vec<Vec<f64>>>,
}

/// Evaluate pose, task Jacobian, M, g, b, `Jdot qd` and Lambda at the real configuration
/// `q_real`, `qd_real` (length n each), virtual joints at 0 with zero rate.
pub fn evaluate(model: &Model, q_real: &[f64], qd_real: &[f64]) -> Evaluation {
    let q = model.augment(q_real, 0.0);
    let qd = model.augment(qd_real, 0.0);
    let j = task_jacobian(model, &q);
    let m = mass_matrix(model, &q);
    Evaluation {
        joints: model
            .chain
            .iter()
            .map(|c| model.joint_name(*c).to_string())
            .collect(),
        task_rows: model
            .task_rows
            .iter()
            .map(|r| r.name().to_string())
            .collect(),
        pose: to_rows(&pose(model, &q)),
        jacobian: to_rows(&j),
        mass: to_rows(&m),
        gravity: gravity_torques(model, &q),
        bias: bias_torques(model, &q, &qd),
        jdot_qdot: jdot_qdot(model, &q, &qd),
        lambda: lambda_from(&j, &m).ok().map(|l| to_rows(&l)),
    }
}
