//! The robot kernels by name, with their inputs and output shapes (`DynRobot::evaluate`, shared
//! by the single and the batch forms, runs one).

/// One kernel of a robot (`DynRobot::evaluate` runs it).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kernel {
    /// Pose (4 x 4).
    Pose,
    /// Task Jacobian (m x dof).
    Jacobian,
    /// M (dof x dof).
    MassMatrix,
    /// g (dof).
    Gravity,
    /// b (dof), from q and qd.
    Bias,
    /// `Jdot qd` (m), from q and qd.
    JdotQdot,
    /// Lambda (m x m).
    Lambda,
    /// `M qdd + b + g` (dof), from q, qd, qdd.
    InverseDynamics,
    /// `M^-1 (tau - b - g)` (dof), from q, qd, tau.
    ForwardDynamics,
    /// `M^-1` (dof x dof).
    MassMatrixInverse,
}

/// The names of the extra inputs after `q` (each of length dof).
pub fn extra_inputs(kernel: Kernel) -> &'static [&'static str] {
    match kernel {
        Kernel::Bias | Kernel::JdotQdot => &["qd"],
        Kernel::InverseDynamics => &["qd", "qdd"],
        Kernel::ForwardDynamics => &["qd", "tau"],
        _ => &[],
    }
}

/// The output shape for a robot of dims `(n, dof, m)`.
pub fn output_shape(kernel: Kernel, (_, dof, m): (usize, usize, usize)) -> Vec<usize> {
    match kernel {
        Kernel::Pose => vec![4, 4],
        Kernel::Jacobian => vec![m, dof],
        Kernel::MassMatrix | Kernel::MassMatrixInverse => vec![dof, dof],
        Kernel::Gravity | Kernel::Bias | Kernel::InverseDynamics | Kernel::ForwardDynamics => {
            vec![dof]
        }
        Kernel::JdotQdot => vec![m],
        Kernel::Lambda => vec![m, m],
    }
}
