//! Robots behind one object-safe interface with dynamic sizes: the generated kernels of the
//! shipped robots and the faer reference (`vjoint_sim::ReferenceRobot`), both through the
//! `vjoint_kernel::Robot` trait, so that Python sees the numbers the Rust side computes.
//!
//! The kernels are const-generic in `N` (real joints), `D` (chain joints) and `M` (task rows);
//! [`Fixed`] holds one such robot and copies slices into and out of fixed-size arrays on the
//! stack (no allocation). The reference robots are dispatched over the dimensions the
//! experiments build them for (`vjoint_experiments::robots::REFERENCE_DIMENSIONS`).

use vjoint_model::Model;
use vjoint_runtime::{KernelError, Robot};
use vjoint_sim::ReferenceRobot;

use crate::arrays::array;
use crate::controller::{self, DynController};
use crate::kernels::Kernel;

/// One robot with dynamic sizes. Slices are checked by the Python layer: `q` has `n` entries,
/// `qd`, `qdd`, `tau` have `dof`, outputs have the size of the quantity (row-major).
pub trait DynRobot: Send + Sync {
    /// `(n, dof, m)`.
    fn dims(&self) -> (usize, usize, usize);
    /// `generated (name)` or `reference`.
    fn kernels(&self) -> String;
    /// Control-point pose (16).
    fn pose(&self, q: &[f64], out: &mut [f64]);
    /// Task Jacobian (`m * dof`).
    fn jacobian(&self, q: &[f64], out: &mut [f64]);
    /// Mass matrix (`dof * dof`).
    fn mass_matrix(&self, q: &[f64], out: &mut [f64]);
    /// Gravity torques (`dof`).
    fn gravity(&self, q: &[f64], out: &mut [f64]);
    /// Coriolis/centrifugal torques (`dof`).
    fn bias(&self, q: &[f64], qd: &[f64], out: &mut [f64]);
    /// `Jdot qd` (`m`).
    fn jdot_qdot(&self, q: &[f64], qd: &[f64], out: &mut [f64]);
    /// Lambda (`m * m`).
    fn operational_space_inertia(&self, q: &[f64], out: &mut [f64]) -> Result<(), KernelError>;
    /// `M qdd + b + g` (`dof`).
    fn inverse_dynamics(&self, q: &[f64], qd: &[f64], qdd: &[f64], out: &mut [f64]);
    /// `M^-1 (tau - b - g)` (`dof`).
    fn forward_dynamics(
        &self,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        out: &mut [f64],
    ) -> Result<(), KernelError>;
    /// `M^-1` (`dof * dof`).
    fn mass_matrix_inverse(&self, q: &[f64], out: &mut [f64]) -> Result<(), KernelError>;
    /// Evaluate `kernel` at `q` and the extra inputs ([`extra_inputs`](crate::kernels::extra_inputs))
    /// into `out` (its output size, [`output_shape`](crate::kernels::output_shape)).
    fn evaluate(
        &self,
        kernel: Kernel,
        q: &[f64],
        extra: &[&[f64]],
        out: &mut [f64],
    ) -> Result<(), KernelError> {
        match kernel {
            Kernel::Pose => self.pose(q, out),
            Kernel::Jacobian => self.jacobian(q, out),
            Kernel::MassMatrix => self.mass_matrix(q, out),
            Kernel::Gravity => self.gravity(q, out),
            Kernel::Bias => self.bias(q, extra[0], out),
            Kernel::JdotQdot => self.jdot_qdot(q, extra[0], out),
            Kernel::Lambda => return self.operational_space_inertia(q, out),
            Kernel::InverseDynamics => self.inverse_dynamics(q, extra[0], extra[1], out),
            Kernel::ForwardDynamics => return self.forward_dynamics(q, extra[0], extra[1], out),
            Kernel::MassMatrixInverse => return self.mass_matrix_inverse(q, out),
        }
        Ok(())
    }
    /// `kernel` over `rows` states at once by the robot's generated batch kernels
    /// (`<kernel>_batch` of `vjoint-generated`, bit for bit the one-state kernels): `q` holds
    /// `rows * n` entries, each of `extra` `rows * dof` (row-major), `out` `rows` outputs. `None`
    /// where the robot has no batch form of `kernel` (the reference robots, the kernels without
    /// one): the caller evaluates state by state. Otherwise each state's status.
    fn batch(
        &self,
        _kernel: Kernel,
        _q: &[f64],
        _extra: &[&[f64]],
        _out: &mut [f64],
    ) -> Option<Vec<Result<(), KernelError>>> {
        None
    }
    /// A controller on this robot.
    fn controller(
        &self,
        name: &str,
        gains: &vjoint_experiments::controllers::Gains,
    ) -> Result<Box<dyn DynController>, String>;
}

/// A const-generic robot as a [`DynRobot`].
pub struct Fixed<R, const N: usize, const D: usize, const M: usize> {
    robot: R,
    kernels: String,
    batch: Option<BatchKernels<N, D, M>>,
}

/// `Result` of one state of a batch kernel that can fail.
type Each<T> = Result<T, KernelError>;

/// A batch of `N`-vectors (one joint configuration per state).
type States<const N: usize> = [[f64; N]];
/// A batch of `D x D` matrices.
type Matrices<const D: usize> = [[[f64; D]; D]];
/// A batch of results, one per state, for the kernels that can fail.
type Results<T> = [Each<T>];

/// The batch kernels of one generated robot module (`<kernel>_batch`), as function pointers.
pub struct BatchKernels<const N: usize, const D: usize, const M: usize> {
    /// `mass_matrix_batch`.
    pub mass_matrix: fn(&States<N>, &mut Matrices<D>) -> usize,
    /// `gravity_batch`.
    pub gravity: fn(&States<N>, &mut States<D>) -> usize,
    /// `inverse_dynamics_batch`.
    pub inverse_dynamics: fn(&States<N>, &States<D>, &States<D>, &mut States<D>) -> usize,
    /// `mass_matrix_inverse_batch`.
    pub mass_matrix_inverse: fn(&States<N>, &mut Results<[[f64; D]; D]>) -> usize,
    /// `forward_dynamics_batch`.
    pub forward_dynamics: fn(&States<N>, &States<D>, &States<D>, &mut Results<[f64; D]>) -> usize,
    /// `operational_space_inertia_batch`.
    pub operational_space_inertia: fn(&States<N>, &mut Results<[[f64; M]; M]>) -> usize,
}

/// The [`BatchKernels`] of a generated module.
macro_rules! batch_kernels {
    ($m:path) => {{
        use $m as module;
        Some(BatchKernels {
            mass_matrix: module::mass_matrix_batch,
            gravity: module::gravity_batch,
            inverse_dynamics: module::inverse_dynamics_batch,
            mass_matrix_inverse: module::mass_matrix_inverse_batch,
            forward_dynamics: module::forward_dynamics_batch,
            operational_space_inertia: module::operational_space_inertia_batch,
        })
    }};
}

/// Rows of `C` entries of a row-major slice.
fn states<const C: usize>(flat: &[f64]) -> Vec<[f64; C]> {
    flat.chunks_exact(C).map(array).collect()
}

/// The outputs of a batch whose states can fail into `out` (`size` entries each), the status
/// of each state returned.
fn write_each<T>(
    values: &[Each<T>],
    size: usize,
    out: &mut [f64],
    write: impl Fn(&T, &mut [f64]),
) -> Vec<Result<(), KernelError>> {
    values
        .iter()
        .zip(out.chunks_exact_mut(size.max(1)))
        .map(|(v, chunk)| v.as_ref().map(|x| write(x, chunk)).map_err(|e| *e))
        .collect()
}

fn write_rows<const C: usize>(rows: &[[f64; C]], out: &mut [f64]) {
    for (chunk, row) in out.chunks_exact_mut(C).zip(rows) {
        chunk.copy_from_slice(row);
    }
}

impl<R, const N: usize, const D: usize, const M: usize> DynRobot for Fixed<R, N, D, M>
where
    R: Robot<N, D, M> + Clone + Send + Sync + 'static,
{
    fn dims(&self) -> (usize, usize, usize) {
        (N, D, M)
    }
    fn kernels(&self) -> String {
        self.kernels.clone()
    }
    fn pose(&self, q: &[f64], out: &mut [f64]) {
        write_rows(&self.robot.pose(&array(q)), out);
    }
    fn jacobian(&self, q: &[f64], out: &mut [f64]) {
        write_rows(&self.robot.jacobian(&array(q)), out);
    }
    fn mass_matrix(&self, q: &[f64], out: &mut [f64]) {
        write_rows(&self.robot.mass_matrix(&array(q)), out);
    }
    fn gravity(&self, q: &[f64], out: &mut [f64]) {
        out.copy_from_slice(&self.robot.gravity(&array(q)));
    }
    fn bias(&self, q: &[f64], qd: &[f64], out: &mut [f64]) {
        out.copy_from_slice(&self.robot.bias(&array(q), &array(qd)));
    }
    fn jdot_qdot(&self, q: &[f64], qd: &[f64], out: &mut [f64]) {
        out.copy_from_slice(&self.robot.jdot_qdot(&array(q), &array(qd)));
    }
    fn operational_space_inertia(&self, q: &[f64], out: &mut [f64]) -> Result<(), KernelError> {
        write_rows(&self.robot.operational_space_inertia(&array(q))?, out);
        Ok(())
    }
    fn inverse_dynamics(&self, q: &[f64], qd: &[f64], qdd: &[f64], out: &mut [f64]) {
        out.copy_from_slice(
            &self
                .robot
                .inverse_dynamics(&array(q), &array(qd), &array(qdd)),
        );
    }
    fn forward_dynamics(
        &self,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        out: &mut [f64],
    ) -> Result<(), KernelError> {
        out.copy_from_slice(
            &self
                .robot
                .forward_dynamics(&array(q), &array(qd), &array(tau))?,
        );
        Ok(())
    }
    fn mass_matrix_inverse(&self, q: &[f64], out: &mut [f64]) -> Result<(), KernelError> {
        write_rows(&self.robot.mass_matrix_inverse(&array(q))?, out);
        Ok(())
    }
    fn batch(
        &self,
        kernel: Kernel,
        q: &[f64],
        extra: &[&[f64]],
        out: &mut [f64],
    ) -> Option<Vec<Result<(), KernelError>>> {
        let f = self.batch.as_ref()?;
        let q = states::<N>(q);
        let rows = q.len();
        let input = |k: usize| states::<D>(extra[k]);
        Some(match kernel {
            Kernel::MassMatrix => {
                let mut v = vec![[[0.0; D]; D]; rows];
                (f.mass_matrix)(&q, &mut v);
                write_rows(v.as_flattened(), out);
                vec![Ok(()); rows]
            }
            Kernel::Gravity => {
                let mut v = vec![[0.0; D]; rows];
                (f.gravity)(&q, &mut v);
                write_rows(&v, out);
                vec![Ok(()); rows]
            }
            Kernel::InverseDynamics => {
                let mut v = vec![[0.0; D]; rows];
                (f.inverse_dynamics)(&q, &input(0), &input(1), &mut v);
                write_rows(&v, out);
                vec![Ok(()); rows]
            }
            Kernel::MassMatrixInverse => {
                let mut v = vec![Ok([[0.0; D]; D]); rows];
                (f.mass_matrix_inverse)(&q, &mut v);
                write_each(&v, D * D, out, |m, chunk| write_rows(m, chunk))
            }
            Kernel::ForwardDynamics => {
                let mut v = vec![Ok([0.0; D]); rows];
                (f.forward_dynamics)(&q, &input(0), &input(1), &mut v);
                write_each(&v, D, out, |x, chunk| chunk.copy_from_slice(x))
            }
            Kernel::Lambda => {
                let mut v = vec![Ok([[0.0; M]; M]); rows];
                (f.operational_space_inertia)(&q, &mut v);
                write_each(&v, M * M, out, |m, chunk| write_rows(m, chunk))
            }
            _ => return None,
        })
    }
    fn controller(
        &self,
        name: &str,
        gains: &vjoint_experiments::controllers::Gains,
    ) -> Result<Box<dyn DynController>, String> {
        controller::build(&self.robot, name, gains)
    }
}

fn fixed<R, const N: usize, const D: usize, const M: usize>(
    robot: R,
    kernels: String,
    batch: Option<BatchKernels<N, D, M>>,
) -> Box<dyn DynRobot>
where
    R: Robot<N, D, M> + Clone + Send + Sync + 'static,
{
    Box::new(Fixed::<R, N, D, M> {
        robot,
        kernels,
        batch,
    })
}

/// The dimensions the reference robots are built for: the experiments' list (a test checks
/// that they agree).
macro_rules! reference_dispatch {
    ($model:expr; $( ($n:literal, $d:literal, $m:literal) ),* $(,)?) => {
        match ($model.n_real(), $model.dof(), $model.task_dim()) {
            $(
                ($n, $d, $m) => ReferenceRobot::<$n, $d, $m>::new($model)
                    .map(|r| fixed::<_, $n, $d, $m>(r, "reference".to_string(), None))
                    .map_err(|e| e.to_string()),
            )*
            _ => Err(vjoint_experiments::robots::unsupported($model)),
        }
    };
}

/// The faer reference of `model` as a [`DynRobot`].
///
/// # Errors
/// Dimensions outside `vjoint_experiments::robots::REFERENCE_DIMENSIONS`.
pub fn reference_robot(model: &Model) -> Result<Box<dyn DynRobot>, String> {
    let dims = (model.n_real(), model.dof(), model.task_dim());
    if !vjoint_experiments::robots::REFERENCE_DIMENSIONS.contains(&dims) {
        return Err(vjoint_experiments::robots::unsupported(model));
    }
    vjoint_experiments::reference_dimensions!(reference_dispatch!(model;))
}

/// The generated kernels of `model`, if it is one of the compiled robots (matched by the
/// fingerprint of its validated model, as `vjoint simulate` matches it).
pub fn generated_robot(model: &Model) -> Option<Box<dyn DynRobot>> {
    use vjoint_generated as g;
    let name = vjoint_experiments::robots::compiled_name(model)?;
    let label = format!("generated ({name})");
    Some(match name {
        "puma560" => fixed::<
            _,
            { g::puma560::N_REAL },
            { g::puma560::DOF },
            { g::puma560::TASK_DIM },
        >(g::puma560::Puma560, label, batch_kernels!(g::puma560)),
        "puma560_plain" => fixed::<
            _,
            { g::puma560_plain::N_REAL },
            { g::puma560_plain::DOF },
            { g::puma560_plain::TASK_DIM },
        >(
            g::puma560_plain::Puma560Plain,
            label,
            batch_kernels!(g::puma560_plain),
        ),
        "planar2" => fixed::<
            _,
            { g::planar2::N_REAL },
            { g::planar2::DOF },
            { g::planar2::TASK_DIM },
        >(g::planar2::Planar2, label, None),
        "ur5e" => fixed::<_, { g::ur5e::N_REAL }, { g::ur5e::DOF }, { g::ur5e::TASK_DIM }>(
            g::ur5e::Ur5e,
            label,
            None,
        ),
        "ur5e_plain" => fixed::<
            _,
            { g::ur5e_plain::N_REAL },
            { g::ur5e_plain::DOF },
            { g::ur5e_plain::TASK_DIM },
        >(g::ur5e_plain::Ur5ePlain, label, None),
        "panda" => fixed::<_, { g::panda::N_REAL }, { g::panda::DOF }, { g::panda::TASK_DIM }>(
            g::panda::Panda,
            label,
            None,
        ),
        "panda_plain" => fixed::<
            _,
            { g::panda_plain::N_REAL },
            { g::panda_plain::DOF },
            { g::panda_plain::TASK_DIM },
        >(g::panda_plain::PandaPlain, label, None),
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    /// Every dimension the dispatch covers fits the package's fixed-size row buffers.
    #[test]
    fn reference_dimensions_fit_the_row_buffers() {
        let largest = vjoint_experiments::robots::REFERENCE_DIMENSIONS
            .iter()
            .map(|d| d.1)
            .max();
        assert!(largest <= Some(crate::arrays::MAX_ROW));
    }
}
