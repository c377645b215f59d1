//! The plant a scenario runs on, as plain data: which code integrates the arm
//! ([`PlantModel`]), its imperfections ([`PlantOptions`]), and a scenario's plant section
//! ([`ScenarioPlant`]: its non-ideal plant, which plants run by default, seeded model error).

use vjoint_sim::{ModelError, SensorNoise};

/// Which code integrates the simulated real arm.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum PlantModel {
    /// The faer reference (CRBA, RNEA, a runtime `L D L^T`) on the model without its virtual
    /// joints: independent of the controller's generated kernels. The default.
    #[default]
    Reference,
    /// The generated forward dynamics of the arm without virtual joints (its compiled plain
    /// counterpart, `vjoint_generated::puma560_plain` for the PUMA scenarios, see
    /// [`crate::robots::generated_plant`]): one straight-line kernel per evaluation, much
    /// faster, but the same generator as the controller's kernels. Arms without such a
    /// generated module (the planar arm, whose shipped kernels carry a virtual joint) fall
    /// back to the reference; the run records which one ran (`Run::plant_model`).
    Generated,
}

impl PlantModel {
    /// `reference` or `generated`.
    pub fn name(self) -> &'static str {
        match self {
            PlantModel::Reference => "reference",
            PlantModel::Generated => "generated",
        }
    }
}

/// Plant options: the paper scenarios run once on a perfect plant and once with these on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantOptions {
    /// Gaussian sensor noise, if any.
    pub noise: Option<SensorNoise>,
    /// Torque-command delay in plant steps (1 ms each).
    pub delay_steps: usize,
    /// Viscous friction on every joint (N m s/rad).
    pub friction: f64,
    /// The code that integrates the arm (default: the reference).
    pub model: PlantModel,
    /// A seeded perturbation of the plant's inertial parameters (`vjoint_sim::perturb`); the
    /// controller keeps the nominal kernels. A generated plant cannot be perturbed (its
    /// parameters are compiled in), so model error always runs on the reference plant
    /// (the run records it, `Run::plant_model`). `None`: the plant is the nominal model.
    pub model_error: Option<ModelError>,
}

impl PlantOptions {
    /// A perfect plant.
    pub const IDEAL: PlantOptions = PlantOptions {
        noise: None,
        delay_steps: 0,
        friction: 0.0,
        model: PlantModel::Reference,
        model_error: None,
    };

    /// Sensor noise (1e-5 rad on q, 1e-3 rad/s on qd), a 1 ms command delay and light viscous
    /// friction: an encoder-grade real arm.
    pub fn realistic() -> PlantOptions {
        PlantOptions {
            noise: Some(SensorNoise {
                q_std: 1e-5,
                qd_std: 1e-3,
                seed: 0x5eed,
            }),
            delay_steps: 1,
            friction: 0.05,
            model: PlantModel::Reference,
            model_error: None,
        }
    }

    /// The same options with the arm integrated by `model`.
    pub fn with_model(self, model: PlantModel) -> PlantOptions {
        PlantOptions { model, ..self }
    }

    /// The same options with the plant's model perturbed by `error`.
    pub fn with_model_error(self, error: ModelError) -> PlantOptions {
        PlantOptions {
            model_error: Some(error),
            ..self
        }
    }

    /// The model error: 10 % on masses, inertias and rotor inertias, centres of mass
    /// shifted by up to 5 mm, on an otherwise ideal plant, with seed `seed`.
    pub fn model_error(seed: u64) -> PlantOptions {
        PlantOptions::IDEAL.with_model_error(ModelError::new(0.1, 0.005, seed))
    }

    /// Whether noise, delay or friction is switched on (model error is recorded apart, in
    /// the run's `Run::model_error`).
    pub fn is_ideal(&self) -> bool {
        self.noise.is_none() && self.delay_steps == 0 && self.friction == 0.0
    }
}

/// Which plants a scenario runs on by default (`--plant` overrides).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum PlantRuns {
    /// The perfect plant only.
    Ideal,
    /// The scenario's plant (noise, delay, friction, model error) only.
    Realistic,
    /// Both, the perfect one first.
    #[default]
    Both,
}

/// Seeded model error of the plant (`[plant] model_error`): the plant's link masses and
/// inertias scaled by up to `1 +- mass` and `1 +- inertia`, centres of mass shifted by up to
/// `com` metres per axis, rotor inertias scaled by up to `1 +- rotor`, one plant per seed,
/// while the controller keeps the nominal kernels.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelErrorSpec {
    /// Relative mass error bound.
    pub mass: f64,
    /// Relative inertia error bound.
    pub inertia: f64,
    /// Centre-of-mass shift bound per axis (m).
    pub com: f64,
    /// Relative rotor inertia error bound.
    pub rotor: f64,
    /// One perturbed plant per seed.
    pub seeds: Vec<u64>,
}

/// The plant options of a scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct ScenarioPlant {
    /// The scenario's non-ideal plant (noise, delay, friction); default
    /// [`PlantOptions::realistic`].
    pub realistic: PlantOptions,
    /// The code that integrates the arm, on every run (`--plant-model` overrides).
    pub model: PlantModel,
    /// Which plants run by default.
    pub runs: PlantRuns,
    /// Seeded model error of the scenario's plant, if any.
    pub model_error: Option<ModelErrorSpec>,
}

impl ScenarioPlant {
    /// The model error of the scenario's plant, one per seed (empty without model error).
    pub fn model_errors(&self) -> Vec<vjoint_sim::ModelError> {
        self.model_error.as_ref().map_or(Vec::new(), |e| {
            e.seeds
                .iter()
                .map(|&seed| vjoint_sim::ModelError {
                    mass: e.mass,
                    inertia: e.inertia,
                    com: e.com,
                    rotor_inertia: e.rotor,
                    seed,
                })
                .collect()
        })
    }
}

impl Default for ScenarioPlant {
    fn default() -> Self {
        ScenarioPlant {
            realistic: PlantOptions::realistic(),
            model: PlantModel::Reference,
            runs: PlantRuns::Both,
            model_error: None,
        }
    }
}
