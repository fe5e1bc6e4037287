//! The 2.5D finite-element model of the track bed–tunnel–soil cross-section (paper §2.2, §3;
//! issue 5): the geometry is invariant along the track (y), so the cross-section (x lateral,
//! z depth) is meshed with 8-node quads carrying three displacement components, and the
//! response is computed per along-track wavenumber k_y and angular frequency ω.
//!
//! Conventions (as everywhere in `model`): time factor e^{+iωt}; along-track transform
//! û(k_y) = ∫u(y)·e^{+ik_y y}dy, u(y) = (1/2π)∫û(k_y)·e^{−ik_y y}dk_y, so ∂/∂y → −ik_y and a
//! point load δ(y) has the flat spectrum 1. A unit load is 1 N at y = 0 (a 3D point force);
//! its transfer û(x, z; ω, k_y) is in m²/N, and u(y) = (1/2π)∫û dk_y in m/N. z is depth
//! (positive downward), x lateral from the line centreline.
//!
//! * `section`: the physical cross-section (layers, tubes, media) from a `config::Site`.
//! * `options`: resolution, domain, PML or Liu boundary, damping model.
//! * `mesh`, `builder`, `ogrid`, `shape`: the body-fitted Q8 mesh.
//! * `element`, `pml`, `assembly`: 2.5D element matrices, PML stretching, the fixed sparse
//!   pattern and Z(ω, k_y) values.
//! * `factor`, `ldlt`: the sparse direct solvers (by default the project's complex-symmetric
//!   supernodal LDLᵀ of D·Z·D⁻¹ with a backward-error check; faer's LBLᵀ of its real
//!   equivalent and complex LU as options), symbolic once, numeric per pair.
//! * `locate`, `solve`: loads and receivers in the mesh, `GroundModel` (rayon over pairs,
//!   reciprocity).
//! * `analytic`, `bessel`: independent reference solutions for validation (full-space 2.5D
//!   Green's function, half-space wavenumber integral).

pub mod analytic;
mod assembly;
pub mod bessel;
mod builder;
pub mod element;
pub mod error;
pub mod factor;
mod ldlt;
pub mod locate;
pub mod mesh;
mod ogrid;
pub mod options;
pub mod pml;
pub mod section;
pub mod shape;
pub mod solve;

pub use error::GroundError;
pub use factor::SparseSolver;
pub use mesh::{build_mesh, DomainBox, Element, Mesh};
pub use options::{
    BoundaryKind, Damping, GroundOptions, PmlOptions, PmlSpeed, CONVERGED_MESH_FACTOR,
};
pub use section::{Layer, Medium, Section, Tube};
pub use solve::{default_receivers, Direction, GroundModel, Load, Receiver, Transfer};
