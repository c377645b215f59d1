//! Small fixed-size linear algebra on row-major const-generic arrays, one file per family:
//!
//! | module | what | reference |
//! |---|---|---|
//! | `products` | `A x`, `A^T x`, `A B`, `A^T`, `A A^T`, `a . b`, 3 x 3 `A B`, `A B^T` | index formulas |
//! | `norms` | `max |a_k|`, `|a|`, finiteness of vectors and matrices | |
//! | `ldlt` | [`Ldlt`]: `A = L D L^T` with a relative pivot test, solves, inverse | Golub & Van Loan 4.1 |
//! | `rotation` | Rodrigues, rotation vectors (exp/log), the orientation error | |
//! | `quaternion` | unit quaternion of a rotation matrix | Shepperd 1978 |
//! | `jacobi` | cyclic Jacobi eigen-decomposition (const-size and slice core), singular values | Golub & Van Loan 8.5 |
//!
//! A matrix `R x C` is `[[f64; C]; R]`, a vector of length `K` is `[f64; K]`; every function
//! documents its argument dimensions. Everything here is `no_std`, allocation-free and
//! panic-free: loops run over the const dimensions only (or over a slice whose length was
//! checked first), so no index can fall out of range. Every item is re-exported here, so the
//! paths are `vjoint_runtime::linalg::NAME` whatever file holds it.

mod jacobi;
mod ldlt;
mod norms;
mod products;
mod quaternion;
mod rotation;

pub use jacobi::{
    JACOBI_MAX_SWEEPS, JACOBI_STOP, ShapeMismatch, jacobi_eigen, jacobi_eigen_in_place,
    singular_values, smallest_singular_value,
};
pub use ldlt::{Ldlt, PivotError};
pub use norms::{all_finite, all_finite_mat, finite_residue, max_abs, norm};
pub use products::{dot, mat_mat_t, mat_mul, mat_t_vec, mat_vec, mat3_mul, mat3_mul_t, transpose};
pub use quaternion::quaternion_from_rotation;
pub use rotation::{orientation_error, rotation_about, rotation_from_vector, rotation_vector};
