//! Wrappers around a robot that hide some of its `Robot` methods, so that a test or a bench
//! runs the trait's defaults (and the runtime's own algebra) on the same kernels.

use vjoint_kernel::{DynamicsTerms, KernelError, OscStepInput, OscStepOutput, Robot, RobotInfo};

/// The methods every robot must have, forwarded to `self.0`.
macro_rules! forward_required {
    () => {
        fn info(&self) -> &RobotInfo<N, D, M> {
            self.0.info()
        }
        fn pose(&self, q: &[f64; N]) -> [[f64; 4]; 4] {
            self.0.pose(q)
        }
        fn jacobian(&self, q: &[f64; N]) -> [[f64; D]; M] {
            self.0.jacobian(q)
        }
        fn mass_matrix(&self, q: &[f64; N]) -> [[f64; D]; D] {
            self.0.mass_matrix(q)
        }
        fn gravity(&self, q: &[f64; N]) -> [f64; D] {
            self.0.gravity(q)
        }
        fn bias(&self, q: &[f64; N], qd: &[f64; D]) -> [f64; D] {
            self.0.bias(q, qd)
        }
        fn jdot_qdot(&self, q: &[f64; N], qd: &[f64; D]) -> [f64; M] {
            self.0.jdot_qdot(q, qd)
        }
        fn operational_space_inertia(&self, q: &[f64; N]) -> Result<[[f64; M]; M], KernelError> {
            self.0.operational_space_inertia(q)
        }
    };
}

/// Only the required methods of a robot: the trait's defaults for all the rest (the six
/// single kernels for `dynamics_terms`, the default inverse and forward dynamics, no
/// generated control step), as a robot crate that overrides nothing would be.
pub struct RequiredOnly<'a, R>(pub &'a R);

impl<const N: usize, const D: usize, const M: usize, R: Robot<N, D, M>> Robot<N, D, M>
    for RequiredOnly<'_, R>
{
    forward_required!();
}

/// The robot's kernels, its fused `dynamics_terms` included, without its generated control
/// steps (the trait's default `None`): the controllers run the runtime's own route on them, as
/// before the generated steps existed.
pub struct KernelsOnly<'a, R>(pub &'a R);

impl<const N: usize, const D: usize, const M: usize, R: Robot<N, D, M>> Robot<N, D, M>
    for KernelsOnly<'_, R>
{
    forward_required!();
    fn dynamics_terms(&self, q: &[f64; N], qd: &[f64; D]) -> DynamicsTerms<N, D, M> {
        self.0.dynamics_terms(q, qd)
    }
}

/// The robot whole, its generated control steps included, counting the calls of
/// `virtual_osc_step` that the robot's step answered (`Some`): a test's evidence that a
/// controller went through the generated step rather than the runtime's algebra.
pub struct StepCounter<'a, R> {
    /// The robot.
    pub robot: &'a R,
    /// Calls of `virtual_osc_step` answered by the robot's own step.
    pub answered: std::cell::Cell<usize>,
}

impl<'a, R> StepCounter<'a, R> {
    /// Count on `robot`, from zero.
    pub fn new(robot: &'a R) -> Self {
        StepCounter {
            robot,
            answered: std::cell::Cell::new(0),
        }
    }
}

impl<const N: usize, const D: usize, const M: usize, R: Robot<N, D, M>> Robot<N, D, M>
    for StepCounter<'_, R>
{
    fn info(&self) -> &RobotInfo<N, D, M> {
        self.robot.info()
    }
    fn pose(&self, q: &[f64; N]) -> [[f64; 4]; 4] {
        self.robot.pose(q)
    }
    fn jacobian(&self, q: &[f64; N]) -> [[f64; D]; M] {
        self.robot.jacobian(q)
    }
    fn mass_matrix(&self, q: &[f64; N]) -> [[f64; D]; D] {
        self.robot.mass_matrix(q)
    }
    fn gravity(&self, q: &[f64; N]) -> [f64; D] {
        self.robot.gravity(q)
    }
    fn bias(&self, q: &[f64; N], qd: &[f64; D]) -> [f64; D] {
        self.robot.bias(q, qd)
    }
    fn jdot_qdot(&self, q: &[f64; N], qd: &[f64; D]) -> [f64; M] {
        self.robot.jdot_qdot(q, qd)
    }
    fn operational_space_inertia(&self, q: &[f64; N]) -> Result<[[f64; M]; M], KernelError> {
        self.robot.operational_space_inertia(q)
    }
    fn dynamics_terms(&self, q: &[f64; N], qd: &[f64; D]) -> DynamicsTerms<N, D, M> {
        self.robot.dynamics_terms(q, qd)
    }
    fn virtual_osc_step(
        &self,
        input: &OscStepInput<N, D, M>,
    ) -> Option<Result<OscStepOutput<D, M>, KernelError>> {
        let out = self.robot.virtual_osc_step(input);
        if out.is_some() {
            self.answered.set(self.answered.get() + 1);
        }
        out
    }
}
