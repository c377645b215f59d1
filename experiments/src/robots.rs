//! Which kernels a spec runs on: a spec among the compiled robots (`vjoint_generated::*`,
//! matched by the fingerprint of its validated model) runs on its generated kernels; any other
//! spec runs on the faer reference ([`vjoint_sim::ReferenceRobot`]), which is const-generic in
//! the number of real joints `N`, the chain length `D` and the task rows `M`, so that it is
//! dispatched over the fixed set [`REFERENCE_DIMENSIONS`].
//!
//! Code that needs the robot as a type implements [`RobotJob`] and hands it to [`with_robot`]
//! (the controller's robot, virtual joints included) or [`with_real_arm`] (the arm without its
//! virtual joints, for inverse kinematics).

use vjoint_codegen::generate::fingerprint;
use vjoint_model::Model;
use vjoint_runtime::Robot;
use vjoint_sim::{GeneratedPlant, Plant, ReferenceRobot};

/// The kernels a run used.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kernels {
    /// The generated kernels of this compiled robot (`vjoint_generated::<name>`).
    Generated(&'static str),
    /// The faer reference (`vjoint_sim::ReferenceRobot`): the spec is not among the compiled
    /// robots (or differs from the one compiled under its name).
    Reference,
}

impl Kernels {
    /// `generated (puma560)` or `reference`.
    pub fn describe(self) -> String {
        match self {
            Kernels::Generated(name) => format!("generated ({name})"),
            Kernels::Reference => "reference".to_string(),
        }
    }
}

/// Work that needs the robot as a type: the closure of [`with_robot`].
pub trait RobotJob {
    /// What the job returns.
    type Output;
    /// Do the job with `robot`.
    fn run<R, const N: usize, const D: usize, const M: usize>(self, robot: &R) -> Self::Output
    where
        R: Robot<N, D, M>;
}

/// The one list of reference dimensions: hands them to the macro `$then`, after `$args`
/// (the constant [`REFERENCE_DIMENSIONS`], this crate's dispatch and the Python package's all
/// read it): `reference_dimensions!(my_dispatch!(model;))` expands to
/// `my_dispatch!(model; (2, 2, 2), (2, 3, 2), ...)`.
#[macro_export]
macro_rules! reference_dimensions {
    ($then:ident ! ( $($args:tt)* )) => {
        $then!(
            $($args)*
            (2, 2, 2),
            (2, 3, 2),
            (3, 3, 2),
            (3, 3, 3),
            (3, 4, 3),
            (3, 5, 3),
            (4, 4, 3),
            (4, 5, 3),
            (4, 6, 3),
            (4, 4, 4),
            (4, 5, 4),
            (4, 6, 4),
            (6, 6, 6),
            (6, 7, 6),
            (6, 8, 6),
            (6, 9, 6),
            (6, 10, 6),
            (7, 7, 6),
            (7, 9, 6),
            (7, 10, 6),
            (7, 11, 6),
        )
    };
}

macro_rules! dimension_list {
    ($( ($n:literal, $d:literal, $m:literal) ),* $(,)?) => {
        [$( ($n, $d, $m) ),*]
    };
}

/// `(N, D, M)` (real joints, chain length with the virtual joints, task rows) of the specs that
/// run on the reference kernels: planar arms with 2-3 joints and position tasks, spatial
/// three-joint position arms, four-joint arms with a position task or a SCARA's x, y, z, rz
/// (without and with one or two virtual joints; the tour's URDF arms), and six- and seven-joint arms with the
/// full six-row task, each without and with up to four or five virtual joints.
pub const REFERENCE_DIMENSIONS: [(usize, usize, usize); 21] =
    reference_dimensions!(dimension_list!());

/// The compiled robots: `(module name, fingerprint, N_VIRTUAL)`.
pub fn compiled() -> Vec<(&'static str, u64, usize)> {
    use vjoint_generated as g;
    vec![
        (
            g::puma560::NAME,
            g::puma560::SPEC_FINGERPRINT,
            g::puma560::N_VIRTUAL,
        ),
        (
            g::puma560_plain::NAME,
            g::puma560_plain::SPEC_FINGERPRINT,
            g::puma560_plain::N_VIRTUAL,
        ),
        (
            g::planar2::NAME,
            g::planar2::SPEC_FINGERPRINT,
            g::planar2::N_VIRTUAL,
        ),
        (g::ur5e::NAME, g::ur5e::SPEC_FINGERPRINT, g::ur5e::N_VIRTUAL),
        (
            g::ur5e_plain::NAME,
            g::ur5e_plain::SPEC_FINGERPRINT,
            g::ur5e_plain::N_VIRTUAL,
        ),
        (
            g::panda::NAME,
            g::panda::SPEC_FINGERPRINT,
            g::panda::N_VIRTUAL,
        ),
        (
            g::panda_plain::NAME,
            g::panda_plain::SPEC_FINGERPRINT,
            g::panda_plain::N_VIRTUAL,
        ),
    ]
}

/// The compiled robot generated from exactly this model, if any.
pub fn compiled_name(model: &Model) -> Option<&'static str> {
    let fp = fingerprint(model);
    compiled()
        .into_iter()
        .find(|&(_, f, _)| f == fp)
        .map(|(n, _, _)| n)
}

/// Why a spec cannot run: its dimensions are not in [`REFERENCE_DIMENSIONS`].
pub fn unsupported(model: &Model) -> String {
    format!(
        "{} is not among the compiled robots, and the reference kernels are built for (real joints, chain joints, task rows) in {} only; it has ({}, {}, {})",
        model.name,
        REFERENCE_DIMENSIONS
            .iter()
            .map(|(n, d, m)| format!("({n}, {d}, {m})"))
            .collect::<Vec<_>>()
            .join(", "),
        model.n_real(),
        model.dof(),
        model.task_dim()
    )
}

macro_rules! reference_dispatch {
    ($model:expr, $job:expr; $( ($n:literal, $d:literal, $m:literal) ),* $(,)?) => {
        match ($model.n_real(), $model.dof(), $model.task_dim()) {
            $(
                ($n, $d, $m) => match ReferenceRobot::<$n, $d, $m>::new($model) {
                    Ok(robot) => Ok($job.run(&robot)),
                    Err(e) => Err(e.to_string()),
                },
            )*
            _ => Err(unsupported($model)),
        }
    };
}

/// Run `job` with the robot of `model`: its generated kernels if the model is compiled, else
/// the reference. Returns what ran.
///
/// # Errors
/// The model is not compiled and its dimensions are not in [`REFERENCE_DIMENSIONS`].
pub fn with_robot<J: RobotJob>(model: &Model, job: J) -> Result<(J::Output, Kernels), String> {
    use vjoint_generated as g;
    match compiled_name(model) {
        Some("puma560") => Ok((job.run(&g::puma560::Puma560), Kernels::Generated("puma560"))),
        Some("puma560_plain") => Ok((
            job.run(&g::puma560_plain::Puma560Plain),
            Kernels::Generated("puma560_plain"),
        )),
        Some("planar2") => Ok((job.run(&g::planar2::Planar2), Kernels::Generated("planar2"))),
        Some("ur5e") => Ok((job.run(&g::ur5e::Ur5e), Kernels::Generated("ur5e"))),
        Some("ur5e_plain") => Ok((
            job.run(&g::ur5e_plain::Ur5ePlain),
            Kernels::Generated("ur5e_plain"),
        )),
        Some("panda") => Ok((job.run(&g::panda::Panda), Kernels::Generated("panda"))),
        Some("panda_plain") => Ok((
            job.run(&g::panda_plain::PandaPlain),
            Kernels::Generated("panda_plain"),
        )),
        _ => {
            let out = reference_dimensions!(reference_dispatch!(model, job;))?;
            Ok((out, Kernels::Reference))
        }
    }
}

/// The model of `model`'s real arm (no virtual joints), under the name its compiled plain
/// counterpart would have: `<name>_plain` (the shipped convention), or its own name when it
/// has no virtual joints.
pub fn real_arm(model: &Model) -> Model {
    let mut plain = model.without_virtual_joints();
    if model.n_virtual() > 0 {
        plain.name = format!("{}_plain", model.name);
    }
    plain
}

/// Run `job` on `model`'s real arm (see [`real_arm`]): the compiled plain counterpart's
/// kernels when there is one, else the reference.
///
/// # Errors
/// As [`with_robot`].
pub fn with_real_arm<J: RobotJob>(model: &Model, job: J) -> Result<(J::Output, Kernels), String> {
    with_robot(&real_arm(model), job)
}

/// The generated plant of `model`'s real arm with `N` joints, if its plain counterpart is
/// compiled (`puma560_plain` for the PUMA): the generated forward dynamics.
pub fn generated_plant<const N: usize>(model: &Model) -> Option<(Box<dyn Plant<N>>, &'static str)> {
    use vjoint_generated as g;
    let name = compiled_name(&real_arm(model))?;
    let plant: Box<dyn std::any::Any> = match name {
        "puma560_plain" => {
            let p: Box<dyn Plant<6>> =
                Box::new(GeneratedPlant::<_, 6>(g::puma560_plain::Puma560Plain));
            Box::new(p)
        }
        "ur5e_plain" => {
            let p: Box<dyn Plant<6>> = Box::new(GeneratedPlant::<_, 6>(g::ur5e_plain::Ur5ePlain));
            Box::new(p)
        }
        "panda_plain" => {
            let p: Box<dyn Plant<7>> = Box::new(GeneratedPlant::<_, 6>(g::panda_plain::PandaPlain));
            Box::new(p)
        }
        _ => return None,
    };
    // `N` is generic here: the downcast succeeds exactly when the arm has `N` joints.
    plant
        .downcast::<Box<dyn Plant<N>>>()
        .ok()
        .map(|b| (*b, name))
}
